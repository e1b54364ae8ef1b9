env: antmaze  # task name (see `dgrl envs`)
maze_file: ""  # override the task's maze file (empty: the task's own)
env_protocol: hrac  # named protocol of the task, e.g. antmaze: hrac | dhrl (empty: the task's default)
seed: 11  # one seed for env, sampling, networks and planner
tuning_seeds: 0,1,2  # training seeds this config's settings were chosen on (a run on another is a test run)
high_level: learned  # high level over the same low level
total_steps: 1000000  # environment steps of the whole run
train:
  warmup_steps: 0  # random-action steps before learning
  explore_noise: 0.0333333  # std of Gaussian action noise
  random_eps: 0  # probability of a uniform random action
  updates_per_step: 1  # gradient updates per env step
  end_on_success: false  # training episodes end at the goal
  eval_interval: 10000  # env steps between evaluations
  eval_episodes: 10  # episodes per periodic evaluation
  final_eval_episodes: 50  # episodes of the final evaluation
  eval_seed: -1  # evaluation stream seed (-1: 1000000 + seed, disjoint from training seeds)
  eval_stochastic: false  # evaluation samples a stochastic low level's actions (RIS's protocol)
  update_schedule: episode  # updates interleaved with env steps, or all at each episode's end (HRAC)
  checkpoint_interval: 20000  # env steps between checkpoints
  keep_checkpoints: 2  # newest checkpoints kept
  graph_interval: 10000  # env steps between goal-graph rebuilds
  on_nonfinite: stop  # NaN/Inf in an observation, loss or gradient
  max_rollbacks: 3  # rollbacks per run before stopping
  fault_nan_step: 0  # testing aid: NaN observation at this step
low:
  algo: td3  # low-level learner: TD3+HER, SAC+HER, or RIS's imagined subgoals
  bottleneck: true  # condition the low level on z_q (DGRL) instead of the goal
  train_quantizer: true  # train the goal encoder + VQ (always on with the bottleneck or the graph high level)
  relative_goal: true  # the policy and critics see the goal (with the bottleneck: its code's decoded prototype) minus the achieved goal, and not their own achieved goal (HRAC's no_xy); td3, sac, ris
  td3:
    hidden: 300,300  # actor and critic hidden sizes
    actor_lr: 0.0001  # actor Adam learning rate
    critic_lr: 0.001  # critic Adam learning rate
    gamma: 0.95  # discount
    tau: 0.005  # target network Polyak factor
    batch_size: 128  # transitions per update
    policy_delay: 1  # critic updates per actor update
    target_noise: 0.00666667  # target smoothing noise std
    target_noise_clip: 0.0166667  # target smoothing noise clip
    action_l2: 0  # actor action-magnitude penalty
    critic_loss: huber  # critic regression loss (HRAC: huber)
    critic_weight_decay: 0.0001  # L2 weight decay of the critics' Adam (HRAC: 1e-4)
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
replay:
  capacity: 200000  # transitions kept
  her_strategy: none  # HER goal relabelling
  her_ratio: 0.8  # probability of relabelling a sampled goal
  her_random_ratio: 0  # share of goals drawn from random buffer states (RIS: 0.4)
  her_future_steps: 0  # future: relabel with a goal at most this many steps later (0: up to the episode end)
  goal_source: subgoal  # goal of a transition that is not relabelled: the episode's, or the high level's subgoal at that step (HRAC's controller)
graph:
  window: 10  # max step gap that makes an edge between codes
  edge_cost: mean_steps  # edge cost used by search
  min_edge_count: 1  # observations an edge needs to be searched
planner:
  search: astar  # graph search algorithm
  horizon: 1e+01  # path cost (steps) the next subgoal may lie ahead
  stuck_steps: 30  # steps without progress before a replan
  min_nodes: 10  # graph nodes needed before the planner is used
  max_expansions: 0  # node expansions per search (0: no limit)
  time_limit_ms: 5e+01  # wall time per search (0: no limit)
  geometry: none  # check planned edges: map (FCL on the task's walls: privileged), octomap (FCL on an OctoMap learned from replay); maze / occupancy are older names of the two
  geometry_radius: 0.1  # disc radius of the geometry check
  occupancy_resolution: 0.5  # OctoMap voxel size for geometry=octomap
  geodesic_slack: 1.5  # an edge whose straight line is blocked stands if OMPL's path is at most this times longer
  motion_time_limit_ms: 2e+01  # OMPL time per blocked edge
  max_geometry_replans: 8  # searches per plan with blocked edges
  line_of_sight: true  # with a geometry: hand out the farthest waypoint within the horizon whose straight sweep from the agent is free
  prune_after: 0  # failed traversals that prune an edge (SGM; 0: never)
  bridge_distance: 0  # join graph components closer than this where the geometry's sweep is free (0: off)
  explore_frontier: 0  # training: share of episodes that first go to a frontier node (drawn by 1 / visits within planner.frontier_radius), then chase their goal (0: off)
  frontier_stay: false  # training: a frontier episode that reaches its node goes on to another frontier node within planner.frontier_reach, instead of chasing its goal
  frontier_reach: 4  # world units: how far the next frontier node may be (frontier_stay)
  explore_random_steps: 0  # training: random steps, once per episode, on arriving within planner.frontier_radius of the edge of the graph (a frontier node, or the node of a goal beyond the graph; 0: off)
  recover_steps: 0  # on a stall along a path (planner.stuck_steps without progress), act at random for this many steps before replanning, once per stall (training and evaluation; 0: off)
  reach_radius: 0  # world units: a path node also counts as reached within this distance of its prototype (0: only by its code)
  reach_goal_node: false  # a goal beyond the graph (farther than planner.frontier_radius from its node's prototype) is chased only once the agent has been at that node (its code, or within planner.frontier_radius of its prototype)
  frontier_radius: 2  # world units: nodes within it count towards a node's visit density (explore_frontier)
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
