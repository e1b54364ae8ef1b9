# HRAC on HRAC's AntPush (success within 5 under protocol 'hrac'; env_protocol=dhrl for the strict 0.5).
# Every value below is HRAC's own (trzhang0116/HRAC: main.py's defaults, train.py, hrac.py, utils.py);
# where dgrl keeps a deviation it is named here, off. Known remaining differences (docs/BASELINES.md):
# inputs are normalized, TD targets are not masked at the time limit, the manager's terminal is
# the task's success.
env: antpush
env_protocol: hrac
seed: 0
tuning_seeds: [0, 1, 2]     # seeds earlier dgrl versions of this agent were looked at on; report others
high_level: learned
total_steps: 1000000
train:
  warmup_steps: 0           # train.py: no random warm-up; the manager proposes from step 0
  explore_noise: 0.0333333  # main.py ctrl_noise_sigma 1.0 on torques in [-30, 30]: 1/30 normalized
  random_eps: 0             # no uniform-random actions
  updates_per_step: 1.0     # train.py: the controller trains once per env step of the episode,
  update_schedule: episode  # all at the episode's end; the manager ceil(steps / 10) times
  end_on_success: false     # HRAC ends training episodes only at the time limit
  eval_interval: 10000
  eval_episodes: 10
  final_eval_episodes: 50
  checkpoint_interval: 20000
  graph_interval: 10000
low:
  bottleneck: false
  relative_goal: true       # HRAC's controller: the subgoal relative to x, y, which it does not see (no_xy)
  actor_critic:
    hidden: [300, 300]      # models.py
    batch_size: 128         # main.py ctrl_batch_size
    gamma: 0.95             # main.py ctrl_discount
    actor_lr: 0.0001        # main.py ctrl_act_lr
    critic_lr: 0.001        # main.py ctrl_crit_lr
    tau: 0.005              # main.py ctrl_soft_sync_rate
    policy_delay: 1         # hrac.py Controller.train: actor and targets every iteration
    target_noise: 0.00666667     # hrac.py policy_noise 0.2 in torque units: 0.2/30 normalized
    target_noise_clip: 0.0166667 # noise_clip 0.5 in torque units: 0.5/30
    action_l2: 0            # no action penalty
    critic_loss: huber      # hrac.py: nn.SmoothL1Loss
    critic_weight_decay: 0.0001  # hrac.py: Adam weight_decay 1e-4 on the critic
  vq:
    groups: 2
    codes: 32
    group_dim: 4
replay:
  capacity: 200000          # main.py ctrl_buffer_size
  goal_source: subgoal      # the controller is rewarded for reaching the manager's subgoal,
  her_strategy: none        # -||s + g - s'||, without HER
graph:                      # built in every run, so `dgrl eval --high-level graph` works too
  window: 10
  edge_cost: mean_steps
hrac:
  k: 10                     # manager_propose_freq
  scale: 10                 # train.py man_scale on x, y
  reward_scale: 0.1            # man_rew_scale
  hidden: [300, 300]
  actor_lr: 0.0001          # man_act_lr
  critic_lr: 0.001          # man_crit_lr
  critic_weight_decay: 0.0001
  gamma: 0.99               # man_discount
  tau: 0.005                # man_soft_sync_rate
  batch_size: 128           # man_batch_size
  policy_delay: 1           # hrac.py Manager.train: actor every iteration
  target_noise: 0.2         # hrac.py Manager policy_noise, world units
  target_noise_clip: 0.5    # noise_clip, world units
  target_noise_scaled: false
  explore_noise: 1.0        # man_noise_sigma
  buffer: 200000            # man_buffer_size
  updates_per_proposal: 1
  correction: true          # HIRO off-policy correction, 10 candidates
  correction_samples: 10
  adjacency: true
  adj_hidden: 128           # r_hidden_dim
  adj_embedding: 32         # r_embedding_dim
  adj_lr: 0.0002            # lr_r
  adj_epochs: 25            # r_training_epochs
  adj_batch: 64             # r_batch_size
  adj_pairs_per_epoch: 0    # utils.py MetricDataset: every pair i < j of the cells seen
  adj_interval: 50000       # traj_buffer_size
  adj_cell: 1.0             # train.py rounds x, y to the integer grid
  adj_margin_pos: 1.0       # r_margin_pos
  adj_margin_neg: 1.2       # r_margin_neg
  adj_coeff: 20             # goal_loss_coeff
  adj_wait_for_training: false  # train.py passes a_net to the manager from step 0
