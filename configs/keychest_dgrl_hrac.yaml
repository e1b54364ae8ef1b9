# DGRL + HRAC on HRAC's KeyChest: keychest_hrac.yaml with the DGRL bottleneck on the controller's
# subgoal (encoder, factorized VQ, decoder back to the state space: the seed's appendix C.3); the
# A2C controller sees the code's embedding z_q. Every other value is keychest_hrac.yaml's:
# HRAC on HRAC's KeyChest (trzhang0116/HRAC discrete/: agent.py, main.py, model.py, env.py):
# success = the chest opened (+1 key, +5 chest), protocol 'hrac' (random start). The manager
# proposes subgoals in the state space every k steps; the controller is HRAC's on-policy A2C
# (learning/a2c_agent.h), trained once per episode on that episode, rewarded 1 for reaching its
# subgoal within 0.5 and 0 otherwise, with k-step returns inside each manager interval. Values are
# HRAC's discrete/main.py defaults unless a comment says otherwise. Differences kept
# (experiments/keychest/README.md):
#   - manager: HRAC's proposes absolute goals sigmoid(.) * (rows, cols) over (row, col) alone; this
#     one proposes a subgoal relative to the agent's state within +-hrac.scale, over (row, col,
#     has_key); HRAC's n_noisy_goals=20 adjacency-filtered proposals are not implemented.
#   - "reached": Euclidean distance <= 0.5 over (row, col, has_key) (the seed's C.3); HRAC tests
#     each of (row, col) within 0.5.
#   - the controller's inputs are normalized to [-1, 1] by the grid's size (HRAC feeds raw cells).
# keychest_hrac_dqn.yaml is the same manager over the off-policy DQN low level.
env: keychest
env_protocol: hrac
seed: 0
high_level: learned
total_steps: 2000000        # agent.py: total_training_frames 2000000 for KeyChest
train:
  warmup_steps: 50000       # main.py r_init_steps 50000: random-action steps before training (counted frames)
  random_eps: 0             # exploration is the A2C policy's own sampling
  update_schedule: episode  # agent.py trains both levels once per episode, after it
  end_on_success: true      # env.py: opening the chest ends the episode
  eval_interval: 10000
  eval_episodes: 10         # main.py eval_episodes 50 every 50 episodes; fewer here for time
  eval_stochastic: true     # agent.py step(evaluate=True): actions sampled from the A2C policy
  final_eval_episodes: 50
  checkpoint_interval: 50000
  graph_interval: 10000
low:
  algo: a2c                 # agent.py train_low_level_a2c, model.py LowLevelPolicyNet
  bottleneck: true
  relative_goal: false      # discrete/model.py: the controller sees the whole state and the goal
  actor_critic:
    hidden: [300, 300]      # main.py hidden_dim 300 (model.py: two hidden layers per head)
    actor_lr: 0.0001        # main.py ctrl_lr: one Adam over the policy and value heads
    gamma: 0.99             # main.py ctrl_discount
    critic_weight_decay: 0
  a2c:
    entropy: 0.01           # main.py ctrl_entropy
    horizon: 10             # agent.py compute_return(horizon=self.k): hrac.k
  vq:
    groups: 2
    codes: 32
    group_dim: 4
replay:
  capacity: 1000000
  goal_source: subgoal      # the controller is rewarded for reaching the manager's subgoal,
  her_strategy: none        # without HER (agent.py train_low_level_a2c)
  reach_dims: 2             # agent.py compute_goal_reaching_reward: next_state[:2] (row, col)
  reach_per_component: true # agent.py: |diff| <= 0.5 on each of row and col
graph:                      # built in every run, so `dgrl eval --high-level graph` works too
  window: 10
  edge_cost: mean_steps
hrac:
  k: 10                     # main.py manager_propose_freq
  scale: 10                 # choice: +-10 cells (HRAC: absolute over the whole 13x17 grid; k=10 steps reach 10 cells)
  scale_extra: 1.0e-6       # agent.py goal_dim 2: HRAC's goal is (row, col); has_key stays the state's
  reward_scale: 1.0         # main.py man_rew_scale
  hidden: [300, 300]        # main.py hidden_dim
  actor_lr: 0.0001          # main.py man_act_lr
  critic_lr: 0.001          # main.py man_crit_lr
  critic_weight_decay: 0    # main.py weight_decay_critic
  gamma: 0.99               # main.py man_discount
  tau: 0.001                # main.py man_soft_sync_rate
  batch_size: 64            # main.py man_batch_size
  policy_delay: 2           # main.py man_policy_update_freq (agent.py: the policy loss every 2nd update)
  target_noise: 0           # agent.py train_high_level: actor_h_tgt(next_states, explore_sigma=0.)
  target_noise_clip: 0
  explore_noise: 5.0        # main.py man_noise_sigma
  noisy_goals: 20           # main.py n_noisy_goals, agent.py sample_adjacent_subgoal
  clamp_goals: true         # model.py HighLevelActorNet: the goal clamped to the grid
  buffer: 20000             # main.py man_buffer_size
  updates_per_proposal: 1   # agent.py: max(steps // k, 1) manager updates per episode
  correction: false         # discrete/agent.py has no off-policy correction
  adjacency: true
  adj_hidden: 128           # main.py r_hidden_dim
  adj_embedding: 32         # main.py r_embedding_dim
  adj_lr: 0.0002            # main.py lr_r
  adj_epochs: 25            # main.py r_training_epochs (r_init_epochs 50 for the first: not kept)
  adj_batch: 64             # main.py r_batch_size
  adj_pairs_per_epoch: 0    # metric.py train_anet: every pair of the states seen
  adj_interval: 50000       # main.py r_training_freq (and r_init_steps)
  adj_cell: 1.0             # agent.py update_adj_mat rounds (row, col) to integers
  adj_margin_pos: 1.0       # main.py r_margin_pos
  adj_margin_neg: 1.2       # main.py r_margin_neg
  adj_coeff: 20             # main.py goal_loss_coeff
  adj_wait_for_training: false  # agent.py trains the adjacency net before the manager starts
