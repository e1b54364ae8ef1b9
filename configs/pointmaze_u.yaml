# DGRL on PointMaze-U: TD3+HER low level conditioned on the quantized goal code, goal-graph
# planner as the high level. `dgrl train --help-config` lists every key with its default.
env: pointmaze-u
seed: 0
high_level: graph
total_steps: 100000
train:
  warmup_steps: 2000
  eval_interval: 5000
  eval_episodes: 10
  final_eval_episodes: 50
  checkpoint_interval: 10000
  graph_interval: 2000
  updates_per_step: 0.5
low:
  bottleneck: true
  actor_critic:
    hidden: [256, 256]
    batch_size: 256
    gamma: 0.98
  vq:
    groups: 2
    codes: 32
    group_dim: 4
graph:
  window: 5
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 10
  stuck_steps: 30
