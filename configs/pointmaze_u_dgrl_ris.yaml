# DGRL + RIS (the goal, achieved goals and subgoals through the DGRL encoder + factorized VQ) on PointMaze-U (goal (0, 8) behind the U's wall from
# the start (0, 0); success within 0.5; sparse -1 reward; 300 steps): a small task on which to see
# RIS learn, beside configs/ant-u_dgrl_ris.yaml. Evaluated flat (high_level: none), as in RIS; the
# RIS settings are configs/ant-u_dgrl_ris.yaml's (batch 256 where RIS uses 2048 on a GPU).
# Deviations from RIS's code, for cost on CPU: batch 256 (RIS 2048), 0.5 updates per env step (RIS 1).
env: pointmaze-u
seed: 0
tuning_seeds: [0, 1, 2]
high_level: none
total_steps: 100000
train:
  warmup_steps: 2000
  explore_noise: 0.0        # unused: the Gaussian actor explores by sampling itself
  random_eps: 0.0
  updates_per_step: 0.5
  end_on_success: true      # RIS: reaching the goal ends the episode
  eval_interval: 5000
  eval_episodes: 10
  final_eval_episodes: 50
  eval_stochastic: true     # RIS's train_ant.py evaluates with sampled actions (dgrl eval --actions deterministic: the mean)
  checkpoint_interval: 10000
  graph_interval: 2000
low:
  algo: ris
  bottleneck: true
  actor_critic:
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
