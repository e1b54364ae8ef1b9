# DGRL (TD3+HER on the goal's code, goal-graph planner) on OGBench's large point maze (5 tasks).
# Pass high_level=none for the same low level without the planner.
env: pointmaze-large
seed: 0
high_level: graph
total_steps: 300000
train:
  warmup_steps: 5000
  eval_interval: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  checkpoint_interval: 20000
  graph_interval: 5000
  updates_per_step: 0.5
low:
  bottleneck: true
  actor_critic:
    hidden: [256, 256]
    batch_size: 256
    gamma: 0.98
  vq:
    groups: 2
    codes: 64
    group_dim: 4
graph:
  window: 5
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 10
  stuck_steps: 30
