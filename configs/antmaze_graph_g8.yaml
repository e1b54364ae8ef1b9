# DGRL + goal-graph planner on HRAC's AntMaze: G = 8 groups of 32 codes, a path node also reached
# within 0.5 of its prototype, waypoints at most 10 steps of path cost ahead (experiments/antmaze_groups).
env: antmaze
env_protocol: hrac
seed: 0
tuning_seeds: [0, 1, 2]     # G, horizon and reach radius were chosen on seed 0, prune_after on seeds 0-2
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
  relative_goal: true       # the code's decoded prototype minus x, y, and no x, y (HRAC's controller input)
  actor_critic:
    hidden: [300, 300]
    batch_size: 128
    gamma: 0.95
    actor_lr: 0.0001
    critic_lr: 0.001
  vq:
    groups: 8
    codes: 32
    group_dim: 4
replay:
  capacity: 1000000
graph:
  window: 10
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 10
  reach_radius: 0.5
  stuck_steps: 50
  # SGM's pruning: an edge the agent stalled on leaves the planner's later searches (within an
  # episode in evaluation; within a graph's lifetime in training)
  prune_after: 1
