env: pointmaze-u  # task name (see `dgrl envs`)
maze_file: ""  # override the task's maze file (empty: the task's own)
env_protocol: holdout  # named protocol of the task, e.g. antmaze: hrac | dhrl (empty: the task's default)
seed: 14  # one seed for env, sampling, networks and planner
tuning_seeds: "[]"  # training seeds this config's settings were chosen on (a run on another is a test run)
high_level: none  # high level over the same low level (ris: the episode goal, reporting RIS's subgoals)
total_steps: 100000  # environment steps of the whole run
train:
  warmup_steps: 2000  # random-action steps before learning
  explore_noise: 0.2  # std of Gaussian action noise
  random_eps: 0.1  # probability of a uniform random action
  updates_per_step: 0.5  # gradient updates per env step
  end_on_success: true  # training episodes end at the goal
  eval_interval: 5000  # env steps between evaluations
  eval_episodes: 10  # episodes per periodic evaluation
  final_eval_episodes: 50  # episodes of the final evaluation
  eval_seed: -1  # evaluation stream seed (-1: 1000000 + seed, disjoint from training seeds)
  eval_stochastic: false  # evaluation samples a stochastic low level's actions (RIS's protocol)
  update_schedule: step  # updates interleaved with env steps, or all at each episode's end (HRAC)
  checkpoint_interval: 10000  # env steps between checkpoints
  keep_checkpoints: 2  # newest checkpoints kept
  graph_interval: 2000  # env steps between goal-graph rebuilds
  on_nonfinite: stop  # NaN/Inf in an observation, loss or gradient
  max_rollbacks: 3  # rollbacks per run before stopping
  fault_nan_step: 0  # testing aid: NaN observation at this step
  threads: 1  # threads of this run's updates: 2 runs the twin critics side by side, same numbers as 1
low:
  algo: td3  # low-level learner: TD3+HER, SAC+HER, RIS's imagined subgoals, or for discrete actions DQN+HER, goal-DQN over pixels, or HRAC's on-policy A2C
  bottleneck: true  # condition the low level on z_q (DGRL) instead of the goal
  train_quantizer: true  # train the goal encoder + VQ (always on with the bottleneck or the graph high level)
  relative_goal: false  # the policy and critics see the goal (with the bottleneck: its code's decoded prototype) minus the achieved goal, and not their own achieved goal (HRAC's no_xy); td3, sac, ris
  actor_critic:
    hidden: 256,256  # actor and critic hidden sizes
    actor_lr: 0.001  # actor Adam learning rate (sac: also its temperature's)
    critic_lr: 0.001  # critic Adam learning rate
    gamma: 0.98  # discount
    tau: 0.005  # target network Polyak factor
    batch_size: 256  # transitions per update
    policy_delay: 2  # td3: critic updates per actor update
    target_noise: 0.2  # td3: target smoothing noise std
    target_noise_clip: 0.5  # td3: target smoothing noise clip
    action_l2: 1  # td3: actor action-magnitude penalty
    critic_loss: mse  # critic regression loss (HRAC: huber)
    critic_weight_decay: 0  # L2 weight decay of the critics' Adam (HRAC: 1e-4)
    clip_target: true  # clip TD targets to [-1/(1-gamma), 0] (sparse)
  vq:
    groups: 2  # G: code groups
    codes: 32  # L: codes per group
    group_dim: 4  # size of each group's segment and codeword
    decay: 0.99  # EMA decay of the codebooks
    epsilon: 1e-05  # Laplace smoothing of EMA counts
    commitment: 0.25  # beta of the commitment loss
    hidden: 64,64  # encoder and decoder hidden sizes
    lr: 0.001  # encoder/decoder Adam learning rate
    dead_threshold: 0.01  # EMA count below which a code is dead
    restart_interval: 200  # updates between dead-code restarts (0: never)
    critic_grad: false  # also train the encoder through the critic loss
  ris:
    alpha: 0.1  # ris: weight of the KL to the prior policy in the actor loss
    lambda: 0.1  # ris: temperature of the subgoal advantage weights
    n_ensemble: 10  # ris: subgoals per state forming the prior policy
    epsilon: 1e-16  # ris: added to the prior density before its log
    high_lr: 0.0001  # ris: high-level policy Adam learning rate
    high_hidden: 256,256  # ris: high-level policy hidden sizes
    value_clip: 1e+02  # ris: V clamped to [-value_clip, 0] in subgoal costs
    sac_init_alpha: 1  # sac: initial entropy temperature
  dqn:
    epsilon: 0.1  # dqn: probability of a random action index in training
    double_q: true  # dqn: the online network picks the next action, the target values it
  a2c:
    entropy: 0.01  # a2c: weight of the policy's entropy bonus
    horizon: 10  # a2c: steps of each return segment from the episode's start (HRAC: hrac.k)
  dim:
    feature_dim: 64  # pixel_dqn: size of the representation phi
    critic_dim: 64  # pixel_dqn: size of the DIM critic's embeddings
    lr: 0.0001  # pixel_dqn: Adam learning rate of phi (Deep InfoMax)
    pretrain_updates: 2000  # pixel_dqn: first updates that train phi alone, before the value head
    train_interval: 0  # pixel_dqn: updates between DIM steps after pretraining (0: phi frozen)
  pixel_ris:
    latent_dim: 16  # pixel_ris: size of the encoded state
    channels: 32  # pixel_ris: channels of each conv layer
    encoder_lr: 0.0001  # pixel_ris: Adam learning rate of the encoder (trained by the critic loss)
    translate_pad: 8  # pixel_ris: random translate of batch frames by up to this many pixels (0: none)
    done_on_success: true  # pixel_ris: TD target masked on success as RIS's code (false: no terminal)
replay:
  capacity: 1000000  # transitions kept
  her_strategy: future  # HER goal relabelling
  her_ratio: 0.8  # probability of relabelling a sampled goal
  her_random_ratio: 0  # share of goals drawn from random buffer states (RIS: 0.4)
  her_future_steps: 0  # future: relabel with a goal at most this many steps later (0: up to the episode end)
  reach_dims: 0  # goal components the reward compares (0: all; HRAC's KeyChest: 2, row and col)
  reach_per_component: false  # reward when every compared component is within the threshold (HRAC), not the distance
  goal_source: episode  # goal of a transition that is not relabelled: the episode's, or the high level's subgoal at that step (HRAC's controller)
graph:
  window: 5  # max step gap that makes an edge between codes
  edge_cost: mean_steps  # edge cost used by search
  min_edge_count: 1  # observations an edge needs to be searched
planner:
  search: astar  # graph search algorithm
  horizon: 1e+01  # path cost (steps) the next subgoal may lie ahead
  stuck_steps: 30  # steps without progress before a replan
  min_nodes: 10  # graph nodes needed before the planner is used
  max_expansions: 0  # node expansions per search (0: no limit)
  geometry: none  # check planned edges: map (FCL on the task's walls: privileged), octomap (FCL on an OctoMap learned from replay); with one, waypoints are also the farthest in sight
  geometry_radius: 0.1  # disc radius of the geometry check
  occupancy_resolution: 0.5  # OctoMap voxel size for geometry=octomap
  geodesic_slack: 1.5  # an edge whose straight line is blocked stands if OMPL's path is at most this times longer
  motion_time_limit_ms: 2e+01  # OMPL time per blocked edge
  max_geometry_replans: 8  # searches per plan with blocked edges
  prune_after: 0  # failed traversals that prune an edge (SGM; 0: never)
  reach_radius: 0  # world units: a path node also counts as reached within this distance of its prototype (0: only by its code)
  waypoint_step: 0  # world units: the node's goal handed to the low level lies at most this far from the agent, toward the node (0: the node's mean goal)
hrac:
  k: 10  # env steps per manager subgoal (manager_propose_freq)
  scale: 1e+01  # subgoal bound on goal dims 0-1 (world units)
  scale_extra: 0.5  # subgoal bound on goal dims >= 2
  hidden: 300,300  # manager actor and critic hidden sizes
  actor_lr: 0.0001  # manager actor Adam learning rate
  critic_lr: 0.001  # manager critic Adam learning rate
  critic_weight_decay: 0.0001  # manager critic weight decay
  gamma: 0.99  # manager discount per proposal
  tau: 0.005  # manager target Polyak factor
  batch_size: 128  # manager transitions per update
  policy_delay: 1  # manager critic updates per actor update
  target_noise: 0.2  # target smoothing noise std (world units)
  target_noise_clip: 0.5  # its clip (world units)
  target_noise_scaled: false  # deviation: target noise and clip as fractions of hrac.scale (HRAC: false)
  explore_noise: 1  # proposal exploration std (world units)
  reward_scale: 0.1  # manager reward = this x sum of env rewards
  buffer: 200000  # manager transitions kept
  updates_per_proposal: 1  # manager updates per k env steps
  noisy_goals: 0  # noisy proposals filtered by the adjacency network (HRAC's discrete agent: 20; 0: off)
  clamp_goals: false  # clamp the absolute subgoal to the goal space (HRAC's discrete agent)
  correction: true  # HIRO off-policy correction of replayed subgoals
  correction_samples: 10  # Gaussian correction candidates
  adjacency: true  # train the adjacency network and constrain the manager
  adj_hidden: 128  # adjacency network hidden size (3 layers)
  adj_embedding: 32  # adjacency embedding size
  adj_lr: 0.0002  # adjacency network Adam learning rate
  adj_epochs: 25  # epochs per adjacency (re)training
  adj_batch: 64  # pairs per adjacency step
  adj_pairs_per_epoch: 0  # 0: every pair of seen cells per epoch (HRAC); deviation: this many drawn pairs
  adj_interval: 50000  # training states between adjacency trainings
  adj_cell: 1  # grid cell that discretizes goals for adjacency labels
  adj_max_cells: 1500  # cells the adjacency matrix holds
  adj_margin_pos: 1  # contrastive margin of adjacent pairs
  adj_margin_neg: 1.2  # contrastive margin of non-adjacent pairs
  adj_coeff: 2e+01  # weight of the adjacency constraint on the manager
  adj_wait_for_training: false  # deviation: constrain the manager only after the first adjacency training (HRAC: false)
