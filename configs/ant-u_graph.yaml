# DGRL + goal-graph planner on RIS's U-shaped ant maze (7.5 x 18; evaluation start (-2.25, 7.5)
# -> goal (2.25, 7.5) on the two sides of the central wall; success within 0.5; sparse -1 reward;
# 600 steps; training starts and goals uniform over free space). The low level is the TD3 + HER
# learner of antmaze_graph.yaml (HRAC's 300-300 networks, batch 128) with gamma 0.98 for the
# sparse reward (as pointmaze_u.yaml), conditioned on the quantized code of the goal, seen as
# its decoded prototype relative to x, y (low.relative_goal). The same low level is evaluated
# with the planner (high_level: graph) and flat (`dgrl eval --high-level none`), next to DGRL+RIS
# and RIS (ant-u_dgrl_ris.yaml, ant-u_ris.yaml), which are evaluated flat.
env: ant-u
env_protocol: ris
seed: 0
high_level: graph
total_steps: 1000000
train:
  warmup_steps: 10000
  explore_noise: 0.2
  random_eps: 0.1
  updates_per_step: 0.5
  end_on_success: true      # RIS: reaching the goal ends the episode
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
    gamma: 0.98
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
  horizon: 10
  stuck_steps: 30
