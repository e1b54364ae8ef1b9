# DGRL + goal-graph planner on HRAC's AntMaze, as antmaze_graph.yaml, with frontier exploration:
# half of the training episodes first go (by plan) to a node at the edge of what replay reached,
# drawn with probability 1 / (visits of the nodes within 2 units), then chase their goal from
# there. Without it, a goal beyond what replay has reached maps to the nearest known node, in the
# U-maze often across the middle wall. Evaluation never explores.
env: antmaze
env_protocol: hrac
seed: 0
high_level: graph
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
  bottleneck: true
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
graph:
  window: 10
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 20
  stuck_steps: 50
  explore_frontier: 0.5
  frontier_radius: 2         # world units: visits of nodes this close make a node's density
