# DGRL + goal-graph planner on HRAC's AntMaze, as antmaze_graph_explore.yaml (frontier
# exploration in half the training episodes), with planner.explore_random_steps: an episode that
# arrives at the edge of the graph (its frontier node, or the node of a goal beyond the graph)
# takes 100 random actions there, once (Go-Explore's explore-after-return). Conditioned on an edge
# code the low level only walks back to that code's centre: at 1M steps without it, graph_s0 and
# graph_explore_s0 stopped ~5.3 units from the goal, at the last codes replay had reached, so the
# success threshold of 5 was met only when that edge moved past it. Evaluation never explores.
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
  explore_random_steps: 100  # random steps on arriving at the edge (warm-up: ~1-2 units per 100-200)
