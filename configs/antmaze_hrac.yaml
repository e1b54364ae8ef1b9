# HRAC (no DGRL bottleneck: the controller sees the raw subgoal) on HRAC's AntMaze (U-maze, S = 8, evaluation goal (0, 16),
# success within 5 under protocol 'hrac'; pass env_protocol=dhrl for the strict 0.5 one).
# The controller is TD3 on the ant observation without its x, y and the subgoal relative to them (HRAC's no_xy),
# trained to reach the manager's subgoals (no HER), with HRAC's network sizes (300-300),
# batch 128 and discount.
env: antmaze
env_protocol: hrac
seed: 0
high_level: learned
total_steps: 1000000
train:
  warmup_steps: 10000
  explore_noise: 0.2
  random_eps: 0.1
  updates_per_step: 0.5     # HRAC trains its controller once per env step; half here, for cost (agents_cost.md)
  end_on_success: false     # HRAC ends training episodes only at the time limit
  eval_interval: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  checkpoint_interval: 20000
  graph_interval: 10000
low:
  bottleneck: false
  relative_goal: true       # HRAC's controller: the subgoal relative to x, y, which it does not see (no_xy)
  td3:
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
  goal_source: subgoal      # HRAC's controller: rewarded for reaching the manager's subgoal,
  her_strategy: none        # with the task's reward against it, and no HER
graph:                      # built in every run, so `dgrl eval --high-level graph` works too
  window: 10
  edge_cost: mean_steps
hrac:                       # HRAC's AntMaze settings (anchors 2.1)
  k: 10
  scale: 10
  reward_scale: 0.1
  hidden: [300, 300]
  actor_lr: 0.0001
  critic_lr: 0.001
  gamma: 0.99
  batch_size: 128
  explore_noise: 1.0
  buffer: 200000
  correction: true
  correction_samples: 10
  adjacency: true
  adj_interval: 50000
  adj_cell: 1.0
  adj_coeff: 20
