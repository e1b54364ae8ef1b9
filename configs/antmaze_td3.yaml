# Flat TD3 + HER (no bottleneck, no high level) on HRAC's AntMaze (protocol hrac), HRAC's sizes.
env: antmaze
env_protocol: hrac
seed: 0
high_level: none
total_steps: 1000000
train:
  warmup_steps: 10000
  explore_noise: 0.2
  random_eps: 0.1
  updates_per_step: 0.5
  end_on_success: false     # HRAC ends training episodes only at the time limit
  eval_interval: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  checkpoint_interval: 20000
  graph_interval: 10000
low:
  bottleneck: false
  actor_critic:
    hidden: [300, 300]
    batch_size: 128
    gamma: 0.95
    actor_lr: 0.0001
    critic_lr: 0.001
  vq:
    groups: 2
    codes: 32
    group_dim: 4
replay:
  capacity: 1000000
