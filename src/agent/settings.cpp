#include "agent/settings.h"

#include "core/error.h"

namespace dgrl {

ConfigSchema make_schema(RunConfig* c) {
  ConfigSchema s;
  s.add("env", &c->env, "task name (see `dgrl envs`)");
  s.add("maze_file", &c->maze_file, "override the task's maze file (empty: the task's own)");
  s.add("env_protocol", &c->env_protocol,
        "named protocol of the task, e.g. antmaze: hrac | dhrl (empty: the task's default)");
  s.add("seed", &c->seed, "one seed for env, sampling, networks and planner", 0, 1LL << 62);
  s.add("tuning_seeds", &c->tuning_seeds,
        "training seeds this config's settings were chosen on (a run on another is a test run)",
        0, true);
  s.add("high_level", &c->high_level, "high level over the same low level",
        {"graph", "learned", "none"});

  TrainSettings& t = c->train;
  s.add("total_steps", &t.total_steps, "environment steps of the whole run", 1, 1LL << 40);
  s.add("train.warmup_steps", &t.warmup_steps, "random-action steps before learning", 0, 1LL << 40);
  s.add("train.explore_noise", &t.explore_noise, "std of Gaussian action noise", 0, 10);
  s.add("train.random_eps", &t.random_eps, "probability of a uniform random action", 0, 1);
  s.add("train.updates_per_step", &t.updates_per_step, "gradient updates per env step", 0, 64);
  s.add("train.end_on_success", &t.end_on_success, "training episodes end at the goal");
  s.add("train.eval_interval", &t.eval_interval, "env steps between evaluations", 1, 1LL << 40);
  s.add("train.eval_episodes", &t.eval_episodes, "episodes per periodic evaluation", 1, 100000);
  s.add("train.final_eval_episodes", &t.final_eval_episodes, "episodes of the final evaluation", 1,
        100000);
  s.add("train.eval_seed", &t.eval_seed,
        "evaluation stream seed (-1: 1000000 + seed, disjoint from training seeds)", -1,
        1LL << 62);
  s.add("train.eval_stochastic", &t.eval_stochastic,
        "evaluation samples a stochastic low level's actions (RIS's protocol)");
  s.add("train.update_schedule", &t.update_schedule,
        "updates interleaved with env steps, or all at each episode's end (HRAC)",
        {"step", "episode"});
  s.add("train.checkpoint_interval", &t.checkpoint_interval, "env steps between checkpoints", 1,
        1LL << 40);
  s.add("train.keep_checkpoints", &t.keep_checkpoints, "newest checkpoints kept", 1, 1000);
  s.add("train.graph_interval", &t.graph_interval, "env steps between goal-graph rebuilds", 1,
        1LL << 40);
  s.add("train.on_nonfinite", &t.on_nonfinite, "NaN/Inf in an observation, loss or gradient",
        {"stop", "rollback"});
  s.add("train.max_rollbacks", &t.max_rollbacks, "rollbacks per run before stopping", 0, 1000);
  s.add("train.fault_nan_step", &t.fault_nan_step, "testing aid: NaN observation at this step", 0,
        1LL << 40);

  LowLevelSettings& l = c->low;
  s.add("low.algo", &l.algo, "low-level learner: TD3+HER, SAC+HER, or RIS's imagined subgoals",
        {"td3", "sac", "ris"});
  s.add("low.bottleneck", &l.bottleneck,
        "condition the low level on z_q (DGRL) instead of the goal");
  s.add("low.train_quantizer", &l.train_quantizer,
        "train the goal encoder + VQ (always on with "
        "the bottleneck or the graph high level)");
  s.add("low.relative_goal", &l.relative_goal,
        "the policy and critics see the goal (with the bottleneck: its code's decoded prototype) "
        "minus the achieved goal, and not their own achieved goal (HRAC's no_xy); td3, sac, ris");
  TD3Settings& d = l.td3;
  s.add("low.td3.hidden", &d.hidden, "actor and critic hidden sizes");
  s.add("low.td3.actor_lr", &d.actor_lr, "actor Adam learning rate", 1e-7, 1);
  s.add("low.td3.critic_lr", &d.critic_lr, "critic Adam learning rate", 1e-7, 1);
  s.add("low.td3.gamma", &d.gamma, "discount", 0, 0.9999);
  s.add("low.td3.tau", &d.tau, "target network Polyak factor", 0, 1);
  s.add("low.td3.batch_size", &d.batch_size, "transitions per update", 1, 1 << 16);
  s.add("low.td3.policy_delay", &d.policy_delay, "critic updates per actor update", 1, 100);
  s.add("low.td3.target_noise", &d.target_noise, "target smoothing noise std", 0, 10);
  s.add("low.td3.target_noise_clip", &d.target_noise_clip, "target smoothing noise clip", 0, 10);
  s.add("low.td3.action_l2", &d.action_l2, "actor action-magnitude penalty", 0, 100);
  s.add("low.td3.critic_loss", &d.critic_loss, "critic regression loss (HRAC: huber)",
        {"mse", "huber"});
  s.add("low.td3.critic_weight_decay", &d.critic_weight_decay,
        "L2 weight decay of the critics' Adam (HRAC: 1e-4)", 0, 1);
  s.add("low.td3.clip_target", &d.clip_target, "clip TD targets to [-1/(1-gamma), 0] (sparse)");
  VQSettings& v = l.vq;
  s.add("low.vq.groups", &v.groups, "G: code groups", 1, 64);
  s.add("low.vq.codes", &v.codes, "L: codes per group", 2, 4096);
  s.add("low.vq.group_dim", &v.group_dim, "size of each group's segment and codeword", 1, 256);
  s.add("low.vq.decay", &v.decay, "EMA decay of the codebooks", 0, 0.99999);
  s.add("low.vq.epsilon", &v.epsilon, "Laplace smoothing of EMA counts", 1e-12, 1);
  s.add("low.vq.commitment", &v.commitment, "beta of the commitment loss", 0, 100);
  s.add("low.vq.hidden", &v.hidden, "encoder and decoder hidden sizes");
  s.add("low.vq.lr", &v.lr, "encoder/decoder Adam learning rate", 1e-7, 1);
  s.add("low.vq.dead_threshold", &v.dead_threshold, "EMA count below which a code is dead", 0, 1e6);
  s.add("low.vq.restart_interval", &v.restart_interval,
        "updates between dead-code restarts (0: "
        "never)",
        0, 1 << 30);
  s.add("low.vq.critic_grad", &v.critic_grad, "also train the encoder through the critic loss");
  RISSettings& ri = l.ris;
  s.add("low.ris.alpha", &ri.alpha, "ris: weight of the KL to the prior policy in the actor loss",
        0, 1e4);
  s.add("low.ris.lambda", &ri.lambda, "ris: temperature of the subgoal advantage weights", 1e-6,
        1e6);
  s.add("low.ris.n_ensemble", &ri.n_ensemble, "ris: subgoals per state forming the prior policy", 1,
        1000);
  s.add("low.ris.epsilon", &ri.epsilon, "ris: added to the prior density before its log", 0, 1);
  s.add("low.ris.high_lr", &ri.high_lr, "ris: high-level policy Adam learning rate", 1e-7, 1);
  s.add("low.ris.high_hidden", &ri.high_hidden, "ris: high-level policy hidden sizes");
  s.add("low.ris.value_clip", &ri.value_clip, "ris: V clamped to [-value_clip, 0] in subgoal costs",
        1e-6, 1e9);
  s.add("low.ris.sac_init_alpha", &ri.sac_init_alpha, "sac: initial entropy temperature", 1e-8,
        1e4);

  ReplaySettings& r = c->replay;
  s.add("replay.capacity", &r.capacity, "transitions kept", 1000, 1LL << 34);
  s.add("replay.her_strategy", &r.her_strategy, "HER goal relabelling",
        {"future", "final", "episode", "none"});
  s.add("replay.her_ratio", &r.her_ratio, "probability of relabelling a sampled goal", 0, 1);
  s.add("replay.her_random_ratio", &c->replay.her_random_ratio,
        "share of goals drawn from random buffer states (RIS: 0.4)", 0, 1);
  s.add("replay.her_future_steps", &r.her_future_steps,
        "future: relabel with a goal at most this many steps later (0: up to the episode end)", 0,
        1000000);
  s.add("replay.goal_source", &r.goal_source,
        "goal of a transition that is not relabelled: the episode's, or the high level's subgoal "
        "at that step (HRAC's controller)",
        {"episode", "subgoal"});

  GraphSettings& g = c->graph;
  s.add("graph.window", &g.window, "max step gap that makes an edge between codes", 1, 10000);
  s.add("graph.edge_cost", &g.edge_cost, "edge cost used by search",
        {"mean_steps", "min_steps", "unit", "critic"});
  s.add("graph.min_edge_count", &g.min_edge_count, "observations an edge needs to be searched", 1,
        1 << 30);

  PlannerSettings& p = c->planner;
  s.add("planner.search", &p.search, "graph search algorithm", {"astar", "dijkstra"});
  s.add("planner.horizon", &p.horizon, "path cost (steps) the next subgoal may lie ahead", 0, 1e6);
  s.add("planner.stuck_steps", &p.stuck_steps, "steps without progress before a replan", 1,
        1 << 20);
  s.add("planner.min_nodes", &p.min_nodes, "graph nodes needed before the planner is used", 1,
        1 << 30);
  s.add("planner.max_expansions", &p.max_expansions, "node expansions per search (0: no limit)", 0,
        1LL << 40);
  s.add("planner.time_limit_ms", &p.time_limit_ms, "wall time per search (0: no limit)", 0, 1e7);
  s.add("planner.geometry", &p.geometry,
        "check planned edges: map (FCL on the task's walls: privileged), octomap (FCL on an "
        "OctoMap learned from replay); maze / occupancy are older names of the two",
        {"none", "map", "octomap", "maze", "occupancy"});
  s.add("planner.geometry_radius", &p.geometry_radius, "disc radius of the geometry check", 0, 100);
  s.add("planner.occupancy_resolution", &p.occupancy_resolution,
        "OctoMap voxel size for geometry=octomap", 0.01, 100);
  s.add("planner.geodesic_slack", &p.geodesic_slack,
        "an edge whose straight line is blocked stands if OMPL's path is at most this times "
        "longer",
        1, 100);
  s.add("planner.motion_time_limit_ms", &p.motion_time_limit_ms, "OMPL time per blocked edge", 0.1,
        1e5);
  s.add("planner.max_geometry_replans", &p.max_geometry_replans,
        "searches per plan with blocked edges", 0, 10000);
  s.add("planner.line_of_sight", &p.line_of_sight,
        "with a geometry: hand out the farthest waypoint within the horizon whose straight sweep "
        "from the agent is free");
  s.add("planner.prune_after", &p.prune_after,
        "failed traversals that prune an edge (SGM; 0: never)", 0, 1 << 20);
  s.add("planner.bridge_distance", &p.bridge_distance,
        "join graph components closer than this where the geometry's sweep is free (0: off)", 0,
        1e6);
  s.add("planner.explore_frontier", &p.explore_frontier,
        "training: share of episodes that first go to a frontier node (drawn by 1 / visits "
        "within planner.frontier_radius), then chase their goal (0: off)",
        0, 1);
  s.add("planner.frontier_stay", &p.frontier_stay,
        "training: a frontier episode that reaches its node goes on to another frontier node "
        "within planner.frontier_reach, instead of chasing its goal");
  s.add("planner.frontier_reach", &p.frontier_reach,
        "world units: how far the next frontier node may be (frontier_stay)", 1e-6, 1e9);
  s.add("planner.explore_random_steps", &p.explore_random_steps,
        "training: random steps, once per episode, on arriving within planner.frontier_radius of "
        "the edge of the graph (a frontier node, or the node of a goal beyond the graph; 0: off)",
        0, 1 << 20);
  s.add("planner.recover_steps", &p.recover_steps,
        "on a stall along a path (planner.stuck_steps without progress), act at random for "
        "this many steps before replanning, once per stall (training and evaluation; 0: off)",
        0, 1 << 20);
  s.add("planner.reach_radius", &p.reach_radius,
        "world units: a path node also counts as reached within this distance of its prototype "
        "(0: only by its code)",
        0, 1e9);
  s.add("planner.reach_goal_node", &p.reach_goal_node,
        "a goal beyond the graph (farther than planner.frontier_radius from its node's "
        "prototype) is chased only once the agent has been at that node (its code, or within "
        "planner.frontier_radius of its prototype)");
  s.add("planner.frontier_radius", &p.frontier_radius,
        "world units: nodes within it count towards a node's visit density (explore_frontier)",
        1e-6, 1e9);

  HRACSettings& h = c->hrac;
  s.add("hrac.k", &h.k, "env steps per manager subgoal (manager_propose_freq)", 1, 10000);
  s.add("hrac.scale", &h.scale, "subgoal bound on goal dims 0-1 (world units)", 1e-6, 1e6);
  s.add("hrac.scale_extra", &h.scale_extra, "subgoal bound on goal dims >= 2", 1e-6, 1e6);
  s.add("hrac.hidden", &h.hidden, "manager actor and critic hidden sizes");
  s.add("hrac.actor_lr", &h.actor_lr, "manager actor Adam learning rate", 1e-7, 1);
  s.add("hrac.critic_lr", &h.critic_lr, "manager critic Adam learning rate", 1e-7, 1);
  s.add("hrac.critic_weight_decay", &h.critic_weight_decay, "manager critic weight decay", 0, 1);
  s.add("hrac.gamma", &h.gamma, "manager discount per proposal", 0, 0.9999);
  s.add("hrac.tau", &h.tau, "manager target Polyak factor", 0, 1);
  s.add("hrac.batch_size", &h.batch_size, "manager transitions per update", 1, 1 << 16);
  s.add("hrac.policy_delay", &h.policy_delay, "manager critic updates per actor update", 1, 100);
  s.add("hrac.target_noise", &h.target_noise, "target smoothing noise std (world units)", 0, 1e6);
  s.add("hrac.target_noise_clip", &h.target_noise_clip, "its clip (world units)", 0, 1e6);
  s.add("hrac.target_noise_scaled", &h.target_noise_scaled,
        "deviation: target noise and clip as fractions of hrac.scale (HRAC: false)");
  s.add("hrac.explore_noise", &h.explore_noise, "proposal exploration std (world units)", 0, 1e6);
  s.add("hrac.reward_scale", &h.reward_scale, "manager reward = this x sum of env rewards", 0, 1e6);
  s.add("hrac.buffer", &h.buffer, "manager transitions kept", 1, 1LL << 32);
  s.add("hrac.updates_per_proposal", &h.updates_per_proposal, "manager updates per k env steps", 0,
        1000);
  s.add("hrac.correction", &h.correction, "HIRO off-policy correction of replayed subgoals");
  s.add("hrac.correction_samples", &h.correction_samples, "Gaussian correction candidates", 0,
        1000);
  s.add("hrac.adjacency", &h.adjacency, "train the adjacency network and constrain the manager");
  s.add("hrac.adj_hidden", &h.adj_hidden, "adjacency network hidden size (3 layers)", 1, 1 << 16);
  s.add("hrac.adj_embedding", &h.adj_embedding, "adjacency embedding size", 1, 1 << 16);
  s.add("hrac.adj_lr", &h.adj_lr, "adjacency network Adam learning rate", 1e-7, 1);
  s.add("hrac.adj_epochs", &h.adj_epochs, "epochs per adjacency (re)training", 1, 10000);
  s.add("hrac.adj_batch", &h.adj_batch, "pairs per adjacency step", 2, 1 << 16);
  s.add("hrac.adj_pairs_per_epoch", &h.adj_pairs_per_epoch,
        "0: every pair of seen cells per epoch (HRAC); deviation: this many drawn pairs", 0,
        1 << 28);
  s.add("hrac.adj_interval", &h.adj_interval, "training states between adjacency trainings", 1,
        1LL << 40);
  s.add("hrac.adj_cell", &h.adj_cell, "grid cell that discretizes goals for adjacency labels", 1e-6,
        1e6);
  s.add("hrac.adj_max_cells", &h.adj_max_cells, "cells the adjacency matrix holds", 2, 20000);
  s.add("hrac.adj_margin_pos", &h.adj_margin_pos, "contrastive margin of adjacent pairs", 0, 1e6);
  s.add("hrac.adj_margin_neg", &h.adj_margin_neg, "contrastive margin of non-adjacent pairs", 0,
        1e6);
  s.add("hrac.adj_coeff", &h.adj_coeff, "weight of the adjacency constraint on the manager", 0,
        1e6);
  s.add("hrac.adj_wait_for_training", &h.adj_wait_for_training,
        "deviation: constrain the manager only after the first adjacency training (HRAC: false)");
  return s;
}

void validate(const RunConfig& c, const std::string& src) {
  if (c.low.td3.hidden.empty()) throw Error(src + ": low.td3.hidden: must list at least one size");
  if (c.hrac.hidden.empty()) throw Error(src + ": hrac.hidden: must list at least one size");
  if (c.train.final_eval_episodes <= 0)
    throw Error(src + ": train.final_eval_episodes: must be > 0");
  if (c.replay.her_ratio + c.replay.her_random_ratio > 1 + 1e-12)
    throw Error(src + ": replay.her_random_ratio: her_ratio + her_random_ratio is " +
                std::to_string(c.replay.her_ratio + c.replay.her_random_ratio) +
                "; they are shares of one batch and must sum to at most 1");
  if (c.seed < 0 || c.seed >= kEvalSeedOffset)
    throw Error(src + ": seed: must be in [0, " + std::to_string(kEvalSeedOffset) +
                ") (larger seeds are the evaluation streams')");
}

long long eval_seed(const RunConfig& c) {
  return c.train.eval_seed >= 0 ? c.train.eval_seed : kEvalSeedOffset + c.seed;
}

std::string seed_role(const RunConfig& c) {
  if (c.tuning_seeds.empty()) return "unknown";
  for (int s : c.tuning_seeds)
    if (s == c.seed) return "tuning";
  return "test";
}

RunConfig load_config(const std::string& path, const std::vector<std::string>& overrides,
                      const std::string& overrides_source) {
  RunConfig cfg;
  ConfigSchema s = make_schema(&cfg);
  if (!path.empty()) s.load_yaml_file(path);
  s.apply_overrides(overrides, overrides_source);
  validate(cfg, path.empty() ? "command line" : path);
  return cfg;
}

std::string config_to_yaml(const RunConfig& cfg) {
  RunConfig copy = cfg;
  return make_schema(&copy).to_yaml();
}

}  // namespace dgrl
