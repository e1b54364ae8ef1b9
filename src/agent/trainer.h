#pragma once
// The composition root: wires env, replay, low-level learner, goal graph and high-level
// controller, runs the training loop, evaluates with the documented protocol, and keeps the run
// directory:
//   RUN_DIR/config.yaml            resolved config (every key, with its doc)
//   RUN_DIR/metrics.csv            one row per evaluation (see kMetricColumns)
//   RUN_DIR/graph.json             the goal graph at the latest checkpoint
//   RUN_DIR/checkpoints/ckpt_<step>.bin, RUN_DIR/checkpoints/latest
//   RUN_DIR/final_eval.json        the final evaluation (written when the run completes)
//   RUN_DIR/plans.jsonl            its episodes' plans: one JSON line per episode with every
//                                  search's path as code tuples and their goal-space prototypes
//   RUN_DIR/eval_<hl>.json         `dgrl eval --high-level hl` results (for `dgrl compare`)
//   RUN_DIR/tb/events.out.tfevents.* the metrics rows as TensorBoard scalars (same tags)
//   RUN_DIR/guard.log              non-finite values caught and what was done (only if any)
#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "agent/high_level.h"
#include "agent/settings.h"
#include "core/goal_env.h"
#include "graph/goal_graph.h"
#include "learning/hrac.h"
#include "learning/low_level.h"
#include "learning/replay_buffer.h"
#include "planning/geometry.h"

namespace dgrl {

// Evaluation protocol: `episodes` episodes from the env's evaluation start/goal (ResetMode::kEval;
// the eval env is seeded once with derive_seed(S, "eval") for the evaluation seed S, see
// EvalOptions, so episode i runs task i mod n of a multi-task protocol), deterministic low-level
// actions (or sampled ones, train.eval_stochastic, as RIS evaluates), each episode starting from
// a fresh high level (no pruned edge or other planner state carries over from an earlier episode
// unless EvalOptions::adapt), each ending at success or at the time limit. success_rate = successful episodes /
// episodes; mean_steps = mean episode length over all episodes. Path quality (tasks with a maze):
// path_ratio = mean over successful episodes of (goal-space path length up to the success) /
// (the OMPL geodesic from the episode's start to its goal, planning/motion_planner.h), so 1 is
// optimal; 0 when no episode succeeded.
struct EvalResult {
  std::string env, high_level, protocol;
  std::string protocol_name;  // the named protocol (env_protocol), "default" for the task's own
  std::string geometry;       // the planner's geometry mode (none | map | octomap), for the graph
  long long eval_seed = 0;    // the evaluation stream's seed (EvalOptions::seed, resolved)
  bool adaptation = false;    // planner state carried across episodes (EvalOptions::adapt)
  bool stochastic = false;    // low-level actions sampled rather than deterministic
  int episodes = 0;
  double success_rate = 0;
  bool can_flip = false;    // the env's EnvSpec::can_flip; flipped_rate is in the JSON only then
  double flipped_rate = 0;  // share of episodes that ended upside down
  double mean_steps = 0;
  double mean_final_distance = 0;
  double mean_return = 0;  // mean over episodes of the summed env reward (AntGather's measure)
  double replans_per_episode = 0;
  double search_ms_per_decision = 0;  // mean wall time of one graph search
  double decision_ms_per_step = 0;    // mean wall time of the high level's subgoal() per step
  double path_ratio = 0;              // see above
  // mean over steps of ||subgoal - achieved goal||: how far ahead the high level points the low
  // level (the goal itself when it hands that out); far waypoints make an ant sprint and flip
  double subgoal_distance = 0;
  double geodesic = 0;  // mean OMPL geodesic length over the episodes (0: no maze)
  // graph searches run (first plans and replans)
  long long searches = 0;
  // of those, searches stopped by planner.time_limit_ms / max_expansions without a path: the
  // agent chased the raw goal meanwhile (a graph too large for the budget)
  long long searches_limited = 0;
  std::string to_json() const;
};

class EventWriter;

// One evaluation episode as it happened, for pictures and reports.
// How one evaluation runs, beyond the high level and the episode count.
struct EvalOptions {
  // another named protocol of the task (e.g. antmaze trained under "hrac", success within 5,
  // evaluated under the strict "dhrl", within 0.5); empty: the run's own
  std::string protocol;
  // the evaluation stream's seed; < 0: the run's train.eval_seed (which defaults to
  // kEvalSeedOffset + seed, disjoint from every training seed)
  long long seed = -1;
  // Test-time adaptation: one high level for all episodes, so edges the graph planner pruned in
  // one episode stay pruned in the next. Off for every headline number; results carry the label.
  bool adapt = false;
  // -1: the run's train.eval_stochastic; 0: deterministic actions; 1: sampled (SAC/RIS)
  int stochastic = -1;
};

struct EpisodeTrace {
  Vec start, goal;                      // achieved goal at reset, desired goal
  std::vector<Vec> achieved;            // achieved goal after each step (start not repeated)
  Vec end_observation;                  // the full observation where the episode ended
  std::vector<std::vector<int>> plans;  // graph-node paths of each successful search, in order
  bool success = false;
};

// Where a run's wall time went, seconds since it started (restored on resume).
struct TimeSplit {
  double env = 0, update = 0, plan = 0, graph = 0, eval = 0, total = 0;
};

struct RunSummary {
  long long steps = 0;
  double wall_seconds = 0;
  EvalResult final_eval;
};

class Trainer {
 public:
  // A new run in run_dir (created; must not already hold a run).
  Trainer(const RunConfig& cfg, const std::string& run_dir);
  // Continue the run in run_dir from its latest checkpoint. total_steps, if > 0, replaces the
  // saved total (to extend a finished run).
  static std::unique_ptr<Trainer> resume(const std::string& run_dir, long long total_steps = 0);
  // Load a run's latest state (or the checkpoint file named `checkpoint`, e.g.
  // "ckpt_000000010000.bin") for evaluation or inspection (no training).
  static std::unique_ptr<Trainer> open(const std::string& run_dir,
                                       const std::string& checkpoint = "");
  ~Trainer();

  // Trains until total_steps, writing metrics, checkpoints and the final evaluation.
  // stop_after_steps > 0 makes it return (after a checkpoint) once that many steps were done in
  // this call, which tests use to simulate an interruption.
  RunSummary run(long long stop_after_steps = 0);
  // traces, if given, receives one EpisodeTrace per episode; on_step, if given, is called after
  // every env step with the evaluation env (e.g. to render it) and the subgoal that was chased.
  using StepHook = std::function<void(GoalEnv& env, const Subgoal& subgoal, int episode, int t)>;
  EvalResult evaluate(const std::string& high_level, int episodes,
                      std::vector<EpisodeTrace>* traces = nullptr, const StepHook& on_step = {},
                      const EvalOptions& options = {});

  const RunConfig& config() const { return cfg_; }
  const GoalGraph& graph() const { return graph_; }
  const LowLevelAgent& agent() const { return *agent_; }
  const GoalEnv& env() const { return *env_; }
  long long steps() const { return step_; }
  TimeSplit time_split() const { return {t_env_, t_update_, t_plan_, t_graph_, t_eval_, t_total_}; }
  // One JSON line per traced episode: start, goal, success, steps, end (the last achieved
  // goal), closest_distance (the least distance to the goal over the episode), end_observation
  // (the whole last observation: an ant's torso height and orientation tell a flip from a
  // stall), and each plan as [{node, code, goal}, ...] (what RUN_DIR/plans.jsonl holds).
  std::string plans_jsonl(const std::vector<EpisodeTrace>& traces) const;
  // Rebuilds the goal graph from every achieved goal in replay with the current encoder.
  void rebuild_graph();
  // Writes the trained model alone into out_dir (new; built aside and renamed into place):
  // config.yaml, model.json (source run, checkpoint, step, build), the run's
  // final_eval.json and metrics.csv, and checkpoints/ with one checkpoint holding the policies
  // (LowLevelAgent::save_policy, HRACManager::save_policy), the goal graph, the occupancy map
  // and the counters, but no replay buffer: a few MB where the run's checkpoint has hundreds.
  // `dgrl eval`, `graph export` and `render` open it as they open a run; `train --resume`
  // refuses it.
  void export_model(const std::string& out_dir) const;
  // true when this was opened from an exported model
  bool exported() const { return exported_; }
  const Geometry* geometry() const { return geometry_.get(); }
  // Changes planner.KEY=VALUE settings of an opened run for evaluation (horizon, geometry, ...):
  // they shape no learned state. Anything else is a one-line dgrl::Error. A geometry=octomap
  // asked for here by a run trained without it is learned from the checkpoint's replay.
  // Returns the overrides that changed nothing (the run's own value already), for a note.
  std::vector<std::string> override_planner(const std::vector<std::string>& overrides);
  // the learned high level, or null when the run was trained with another high level
  const HRACManager* manager() const { return manager_.get(); }
  // The high level `name` (graph | learned | none) over this run's graph, low level, geometry,
  // manager and planner settings, as evaluate() runs it: for callers that step an env
  // themselves (the Python module's Agent). It refers to this Trainer's state, so it must not
  // outlive it; throws dgrl::Error for an unknown name or "learned" without a manager.
  std::unique_ptr<HighLevelController> make_controller(const std::string& name);

 private:
  Trainer(const RunConfig& cfg, const std::string& run_dir, bool fresh);
  void checkpoint();
  std::string state_section() const;  // the checkpoint's "state": counters, RNGs, timings
  // name: a checkpoint file in checkpoints/; empty: the one `latest` names, falling back to
  // older ones if it is damaged
  void load_latest(const std::string& name = "");
  void eval_and_log();
  void write_final(const EvalResult& r);
  // Drops metrics rows after the checkpoint's step (and partial rows), and rewrites the
  // TensorBoard file from what is left, so both logs hold each step exactly once.
  void truncate_logs();
  void open_tensorboard(bool fresh);
  // Appends one entry to history.json for a stretch of training that begins now ("start" or
  // "resume"): step, the build (core/build_info.h), BLAS kernels, host and time, so a run trained
  // by several binaries says which trained what.
  void record_history(const char* event);
  // A guard saw a NaN/Inf at `step`: throws RunStopped, or rolls back to the last checkpoint.
  void recover(const std::string& what, long long step);

  RunConfig cfg_;
  std::vector<std::string> hash_keys_;  // config keys the checkpoints' config hash covers
  std::string dir_;
  std::unique_ptr<GoalEnv> env_;
  std::unique_ptr<ReplayBuffer> replay_;
  std::unique_ptr<LowLevelAgent> agent_;
  GoalGraph graph_;
  std::unique_ptr<Geometry> geometry_;  // planner.geometry (null for none)
  OccupancyGrid occupancy_;             // geometry=octomap: the cells replay freed (nx 0: none)
  OccupancySettings occupancy_settings() const;
  void set_occupancy(const std::vector<double>& visited);  // goal_dim values per point
  void occupancy_from_replay();                            // every achieved goal in replay
  void refresh_geometry();                // geometry_ from planner.geometry (and occupancy_)
  std::unique_ptr<HRACManager> manager_;  // the learned high level (high_level: learned)
  // OMPL geodesics of evaluation tasks, by start and goal rounded to 0.5 (eval starts differ by
  // their small noise only), so periodic evaluations plan each task once
  std::map<std::array<long long, 4>, double> geodesic_cache_;
  Rng explore_rng_, sample_rng_;

  long long step_ = 0, episodes_ = 0;
  bool exported_ = false;            // opened from `dgrl export`'s output (no replay)
  std::string checkpoint_file_;      // the checkpoint file this state was loaded from
  std::string loaded_hash_;          // and the config hash it was written with
  int rollbacks_ = 0;                // NaN/Inf rollbacks so far in this run (kept in checkpoints)
  bool fault_fired_ = false;         // train.fault_nan_step fires once per process
  std::unique_ptr<EventWriter> tb_;  // open while training (not for eval/inspection)
  std::string tb_file_;              // its name in RUN_DIR/tb (kept in checkpoints)
  double tb_t0_ = 0;                 // unix time of the run's start: wall_time = t0 + elapsed
  double update_credit_ = 0;
  long long next_eval_ = 0, next_ckpt_ = 0, next_graph_ = 0;
  // rollout statistics since the last metrics row
  long long roll_episodes_ = 0, roll_successes_ = 0;
  long long roll_steps_ = 0, roll_random_steps_ = 0;  // since the last metrics row
  long long roll_flipped_ = 0;  // training episodes since the last row that ended flipped
  UpdateStats last_update_;
  ManagerStats last_manager_;                // the learned high level's latest update (hl/ columns)
  std::vector<std::string> metric_columns_;  // this run's metrics.csv columns, in order
  // wall time split, seconds, since the run started (restored on resume)
  double t_env_ = 0, t_update_ = 0, t_plan_ = 0, t_graph_ = 0, t_eval_ = 0, t_total_ = 0;
};

// Column names of metrics.csv, in order; runs with a learned high level (HRAC) append
// kManagerMetricColumns, graph runs with planner.explore_random_steps train/random_share, and
// envs whose body can flip (EnvSpec::can_flip, the ants) rollout/flipped_rate and
// eval/flipped_rate. A resumed run keeps the columns its file's header names.
extern const std::vector<std::string> kMetricColumns;
extern const std::vector<std::string> kManagerMetricColumns;

}  // namespace dgrl
