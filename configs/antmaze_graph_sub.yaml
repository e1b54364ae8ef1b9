# DGRL + goal-graph planner on HRAC's AntMaze, as antmaze_graph.yaml, with the low level's
# transitions that HER leaves alone keeping the waypoint the planner handed out at that step
# (replay.goal_source: subgoal, as HRAC's controller learns from its manager's subgoals) instead
# of the episode's goal, mostly far across the maze. Why: those transitions are the only ones that
# teach the low level about waypoints it failed to reach; graph_s0/s1 stall ~1-2 units short of
# their waypoints on AntMaze's top arm (see antmaze_graph_near.yaml for the other lever, HER's
# reach).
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
  goal_source: subgoal
graph:
  window: 10
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 20
  stuck_steps: 50
