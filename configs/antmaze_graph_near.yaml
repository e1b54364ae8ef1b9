# DGRL + goal-graph planner on HRAC's AntMaze, as antmaze_graph.yaml, with HER's future goals
# drawn at most 50 steps ahead (replay.her_future_steps; L3P bounds them at 100 on AntMaze).
# Why: the planner hands the low level waypoints ~20 steps of path cost ahead, but an unbounded
# future draw in a 500-step episode is a goal 100+ steps away about half the time, so few
# updates teach the short reaches the plan is made of. graph_s0/s1 (unbounded) plateaued at an evaluation distance
# of ~13 from 150k to 900k steps; at 1M most of graph_s1's final episodes end at x = 8-9 on the
# U's top arm though its graph reaches x = 5.5, and with a horizon of 2-10 they stall at (12, 3).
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
  her_future_steps: 50
graph:
  window: 10
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 20
  stuck_steps: 50
