# DGRL + goal-graph planner on HRAC's AntMaze, as antmaze_graph.yaml with G = 8 groups of 32 codes,
# a path node also reached within 0.5 of its prototype, and waypoints at most 10 steps of path
# cost ahead, in training as in evaluation. Why: with 8 groups the codes tile the maze finely
# (cells of ~0.1 m, the goal's code decodes ~0.1 from it against ~1 with 2 groups), so reaching a
# node's exact code is rare and the reach radius counts the ant as there; nearer waypoints keep
# the ant upright (it flipped in 0.03 of its training episodes against 0.16 with 20 steps).
# Trained as the queue lines antmaze_groups/graph_G8_h10_s* (experiments/scripts/issue4_queue.txt);
# Seeds 0-2 at 1M: 1.00, 0.94, 0.94 (HRAC protocol), 1.00, 0.94, 0.88 strict; results in
# bench/results/antmaze_groups.md and antmaze_groups_notes.md (sessions 27-28).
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
  relative_goal: true       # the code's decoded prototype minus x, y, and no x, y (HRAC's controller input)
  td3:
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
  # SGM's pruning: an edge the agent stalled on (stuck_steps without progress) leaves every later
  # search of this planner (an evaluation's episodes; training's until the next graph rebuild).
  # The three seeds' 1M checkpoints, 50 episodes each, one build: 0.72, 0.32, 0.80 without;
  # 0.96, 0.78, 0.88 with 1; 0.82, 0.66, 0.84 with 2 (bench/results/antmaze_notes.md, session 15)
  prune_after: 1
