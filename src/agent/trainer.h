#pragma once
// The composition root: wires env, replay, low-level learner, goal graph and high-level
// controller, and runs the training loop over its parts, each in a file of its own:
//   agent/run_store.h     the run directory (layout, config.yaml, checkpoints, history, export)
//   agent/evaluator.h     the evaluation protocol (EvalResult, EvalOptions, EpisodeTrace)
//   agent/graph_builder.h the goal graph, its edge costs, the occupancy map and the geometry
//   agent/logger.h        metrics.csv, the progress line and any writer plugged in from above
//   agent/train_state.h   the loop's counters and timings, as checkpoints keep them
#include <csignal>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "agent/evaluator.h"
#include "agent/graph_builder.h"
#include "agent/high_level.h"
#include "agent/logger.h"
#include "agent/run_store.h"
#include "agent/settings.h"
#include "agent/train_state.h"
#include "core/goal_env.h"
#include "core/rng.h"
#include "graph/goal_graph.h"
#include "learning/low_level.h"
#include "learning/replay_buffer.h"
#include "planning/geometry.h"

namespace dgrl {

struct RunSummary {
  long long steps = 0;
  double wall_seconds = 0;
  EvalResult final_eval;  // empty unless the run completed
  bool stopped = false;   // returned early (stop_after_steps or a stop request) after a checkpoint
};

class Trainer {
 public:
  // A new run in run_dir (created; must not already hold a run).
  Trainer(const RunConfig& cfg, const std::string& run_dir);
  // Continue the run in run_dir from its latest checkpoint. total_steps, if > 0, replaces the
  // saved total (to extend a finished run). A run killed before its first checkpoint starts
  // again from step 0 with its config.yaml (its partial metrics.csv and tb/ files cleared).
  static std::unique_ptr<Trainer> resume(const std::string& run_dir, long long total_steps = 0);
  // Load a run's latest state (or the checkpoint file named `checkpoint`, e.g.
  // "ckpt_000000010000.bin") for evaluation or inspection (no training).
  static std::unique_ptr<Trainer> open(const std::string& run_dir,
                                       const std::string& checkpoint = "");
  ~Trainer();

  // Trains until total_steps, writing metrics, checkpoints and the final evaluation.
  // stop_after_steps > 0 makes it return (after a checkpoint) once that many steps were done in
  // this call, which tests use to simulate an interruption; so does a stop request (stop_on).
  RunSummary run(long long stop_after_steps = 0);
  // A flag (set by a signal handler) that, once non-zero, makes run() end the current episode,
  // write a checkpoint and return with RunSummary::stopped: a preempted run resumes exactly.
  void stop_on(const volatile std::sig_atomic_t* flag) { stop_flag_ = flag; }
  // Another destination for the metrics rows (e.g. TensorBoard): it is attached to the rows
  // the run holds so far and receives every later one.
  void add_writer(std::unique_ptr<MetricWriter> writer) { log_.add_writer(std::move(writer)); }

  // traces, if given, receives one EpisodeTrace per episode; on_step, if given, is called after
  // every env step with the evaluation env (e.g. to render it) and the subgoal that was chased.
  using StepHook = Evaluator::StepHook;
  EvalResult evaluate(const std::string& high_level, int episodes,
                      std::vector<EpisodeTrace>* traces = nullptr, const StepHook& on_step = {},
                      const EvalOptions& options = {}) {
    return evaluator_->evaluate(high_level, episodes, traces, on_step, options);
  }

  const RunConfig& config() const { return cfg_; }
  const GoalGraph& graph() const { return graph_->graph(); }
  const LowLevelAgent& agent() const { return *agent_; }
  // the run's goal quantizer: codes of goals, prototypes of codes, codebook statistics
  const GoalQuantizer& quantizer() const { return *quantizer_; }
  const GoalEnv& env() const { return *env_; }
  long long steps() const { return s_.step; }
  TimeSplit time_split() const { return s_.time; }
  // RUN_DIR/plans.jsonl's lines for traced episodes over this run's graph (see plans_jsonl)
  std::string plans_jsonl(const std::vector<EpisodeTrace>& traces) const {
    return dgrl::plans_jsonl(graph(), traces);
  }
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
  const Geometry* geometry() const { return graph_->geometry(); }
  // Changes planner.KEY=VALUE settings of an opened run for evaluation (horizon, geometry, ...):
  // they shape no learned state. Anything else is a one-line dgrl::Error. A geometry=octomap
  // asked for here by a run trained without it is learned from the checkpoint's replay.
  // Returns the overrides that changed nothing (the run's own value already), for a note.
  std::vector<std::string> override_planner(const std::vector<std::string>& overrides);
  // the high level the run trains with, which owns what it learned (HRAC: its manager)
  const HighLevel& high_level() const { return *high_; }
  // The high level `name` (graph | learned | none | ris) for an evaluation over this run's
  // graph, low level, geometry and planner settings, and the training high level's learned state
  // when it is of that kind (make_evaluation_high_level), as evaluate() runs it: for callers that
  // step an env themselves (the Python module's Agent). It refers to this Trainer's state, so it
  // must not outlive it; throws dgrl::Error for an unknown name or "learned" in a run trained
  // without it.
  std::unique_ptr<HighLevel> make_controller(const std::string& name);
  // its kind (config high_level, parsed once)
  HighLevelKind high_level_kind() const { return cfg_.high_level; }

 private:
  Trainer(const RunConfig& cfg, const std::string& run_dir, bool fresh);
  void checkpoint();
  std::string state_section() const;  // the checkpoint's "state": counters, RNGs, log files
  // name: a checkpoint file in checkpoints/; empty: the one `latest` names, falling back to
  // older ones if it is damaged
  void load_latest(const std::string& name = "");
  void load_state(const std::string& section, const std::string& path);
  void eval_and_log();
  // Drops metrics rows after the checkpoint's step (and partial rows), and has every writer
  // rewrite its file from what is left, so each log holds each step exactly once.
  void truncate_logs();
  // A guard saw a NaN/Inf at `step`: throws RunStopped, or rolls back to the last checkpoint.
  void recover(const std::string& what, long long step);
  // the parts a high level is built over, as of now; explore: the training stream, or null
  HighLevelParts high_level_parts(Rng* explore) const;

  RunConfig cfg_;
  std::vector<std::string> hash_keys_;  // config keys the checkpoints' config hash covers
  RunStore store_;
  std::unique_ptr<GoalEnv> env_;
  std::unique_ptr<ReplayBuffer> replay_;
  // The goal quantizer: owned here, trained by agent_ inside its update (its networks are in
  // the learner's checkpoint section), read by graph_ and the graph controller. Declared before
  // them, so it outlives every part that holds it.
  std::unique_ptr<GoalQuantizer> quantizer_;
  std::unique_ptr<LowLevelAgent> agent_;
  std::unique_ptr<GraphBuilder> graph_;  // the goal graph, occupancy map and geometry
  // the one training high level: the trainer reaches it only through HighLevel
  std::unique_ptr<HighLevel> high_;
  std::unique_ptr<Evaluator> evaluator_;
  Logger log_;
  Rng explore_rng_, sample_rng_;
  TrainState s_;

  bool exported_ = false;        // opened from `dgrl export`'s output (no replay)
  std::string checkpoint_file_;  // the checkpoint file this state was loaded from
  std::string loaded_hash_;      // and the config hash it was written with
  bool fault_fired_ = false;     // train.fault_nan_step fires once per process
  const volatile std::sig_atomic_t* stop_flag_ = nullptr;
};

}  // namespace dgrl
