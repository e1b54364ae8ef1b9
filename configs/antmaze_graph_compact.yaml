# The goal-graph planner over a compact code graph on HRAC's AntMaze (experiments/compact_graph):
# one group of 64 codes, so the graph has tens of nodes where G = 8 gives tens of thousands; a
# node is reached when the achieved goal quantizes to its code; the waypoint is the next node on
# the path (coarse nodes lie far apart in path cost, and a node farther on lies around a corner);
# the low level sees the raw goal relative to the ant (HRAC's controller input), not the code.
env: antmaze
env_protocol: hrac
seed: 0
tuning_seeds: [0]           # the codebook size, horizon and raw-goal low level were chosen on seed 0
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
  bottleneck: false         # the low level sees the goal itself (a coarse code's prototype is metres off)
  relative_goal: true       # the goal minus x, y, and no x, y (HRAC's controller input)
  actor_critic:
    hidden: [300, 300]
    batch_size: 128
    gamma: 0.95
    actor_lr: 0.0001
    critic_lr: 0.001
  vq:
    groups: 1
    codes: 64
    group_dim: 4
replay:
  capacity: 1000000
graph:
  window: 10
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 1                # the next node on the path (horizon 10 over-reaches: experiments/compact_graph)
  min_nodes: 2              # plan over however few nodes the codes make
  reach_radius: 0           # a node is reached by its code alone
  stuck_steps: 50
  # SGM's pruning: an edge the agent stalled on leaves the planner's later searches (within an
  # episode in evaluation; within a graph's lifetime in training)
  prune_after: 1
