# DGRL + RIS on RIS's U-shaped ant maze (7.5 x 18; evaluation start (-2.25, 7.5) -> goal
# (2.25, 7.5) on the two sides of the central wall; success within 0.5; sparse -1 reward;
# 600 steps). RIS's imagined subgoals shape the low level in training only: it is evaluated
# flat (high_level: none), as in RIS. The goal, the achieved goals and the subgoals pass
# through the DGRL encoder + factorized VQ (low.bottleneck: true).
# RIS trains with batch 2048 on a GPU; on 2 CPU cores this config uses 256 (stated in results).
# Deviations from RIS's code, for cost on CPU: batch 256 (RIS 2048), 0.5 updates per env step (RIS 1).
env: ant-u
env_protocol: ris
seed: 0
tuning_seeds: [0, 1, 2]
high_level: none
total_steps: 1000000
train:
  warmup_steps: 10000       # RIS: 1e4 random-action steps
  explore_noise: 0.0        # unused: the Gaussian actor explores by sampling itself
  random_eps: 0.0
  updates_per_step: 0.5
  end_on_success: true      # RIS: reaching the goal ends the episode
  eval_interval: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  eval_stochastic: true     # RIS's train_ant.py evaluates with sampled actions (dgrl eval --actions deterministic: the mean)
  checkpoint_interval: 20000
  graph_interval: 10000
low:
  algo: ris
  bottleneck: true
  actor_critic:                      # shared actor-critic settings (RIS: 256-256, Q lr 1e-3, pi lr 1e-3)
    hidden: [256, 256]
    batch_size: 256
    gamma: 0.99
    tau: 0.005
    actor_lr: 0.001
    critic_lr: 0.001
  ris:
    alpha: 0.1
    lambda: 0.1
    n_ensemble: 10
    epsilon: 1.0e-16
    high_lr: 0.0001
  vq:
    groups: 2
    codes: 32
    group_dim: 4
replay:
  capacity: 1000000
  her_strategy: future
  her_ratio: 0.4           # RIS's HER.py split: 40% future goals,
  her_random_ratio: 0.4    # 40% random buffer states, 20% the rollout's own goal
