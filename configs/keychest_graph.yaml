# DGRL + goal-graph planner on HRAC's KeyChest (protocol 'hrac': random start; success = the chest
# opened). The low level is keychest_hrac_dqn.yaml's double DQN (learning/dqn_agent.h, HRAC's
# discrete/main.py sizes, rate and discount) on the goal's code z_q, trained with HER on the
# episode goal (2, 1, 1): the chest with the key. The planner hands it one code of a shortest path
# through the graph of codes seen in replay at a time. The random warm-up is HRAC's r_init_steps.
env: keychest
env_protocol: hrac
seed: 0
high_level: graph
total_steps: 2000000        # HRAC discrete/agent.py: total_training_frames 2000000 for KeyChest
train:
  warmup_steps: 50000       # HRAC main.py r_init_steps: random-action steps first (counted frames)
  random_eps: 0             # exploration is the learner's own (low.dqn.epsilon)
  updates_per_step: 1.0
  update_schedule: episode
  end_on_success: true      # opening the chest ends the episode (HRAC env.py)
  eval_interval: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  checkpoint_interval: 50000
  graph_interval: 10000
low:
  algo: dqn
  bottleneck: true
  relative_goal: false
  actor_critic:
    hidden: [300, 300]      # HRAC main.py hidden_dim
    critic_lr: 0.0001       # HRAC main.py ctrl_lr
    gamma: 0.99             # HRAC main.py ctrl_discount
    batch_size: 64
    tau: 0.005
    critic_loss: mse
  dqn:
    epsilon: 0.1
    double_q: true
  vq:
    groups: 2
    codes: 32
    group_dim: 4
replay:
  capacity: 1000000
  her_strategy: future
  her_ratio: 0.8
graph:
  window: 10                # pairs of codes up to 10 steps apart are edges (HRAC's k)
  edge_cost: mean_steps
planner:
  search: astar
  horizon: 10
  stuck_steps: 30
