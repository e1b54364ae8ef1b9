#pragma once
// The training loop's own state between episodes: counters, schedules, the rollout statistics
// since the last metrics row, the learners' latest losses and the wall-time split. It is what
// the checkpoint's "state" section holds besides the random streams and the log's files, so a
// resumed run continues exactly where the checkpoint was written.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "agent/evaluator.h"
#include "agent/logger.h"
#include "core/goal_env.h"
#include "graph/goal_graph.h"
#include "learning/hrac.h"
#include "learning/low_level.h"

namespace dgrl {

// Where a run's wall time went, seconds since it started (restored on resume).
struct TimeSplit {
  double env = 0, update = 0, plan = 0, graph = 0, eval = 0, total = 0;
};

struct TrainState {
  long long step = 0, episodes = 0;
  double update_credit = 0;  // fractional low-level updates carried to the next step
  long long next_eval = 0, next_ckpt = 0, next_graph = 0;
  // rollout statistics since the last metrics row
  long long roll_episodes = 0, roll_successes = 0;
  long long roll_steps = 0;
  long long roll_flipped = 0;  // training episodes since the last row that ended flipped
  int rollbacks = 0;           // NaN/Inf rollbacks so far in this run
  UpdateStats last_update;
  ManagerStats last_manager;  // the learned high level's latest update (hl/ columns)
  TimeSplit time;

  // the fields as the checkpoint's state section names them
  nlohmann::json to_json() const;
  // Reads them back; fields absent from checkpoints of older versions take their defaults.
  // Throws nlohmann::json exceptions for missing or mistyped fields, dgrl::Error (naming path)
  // for a malformed one.
  static TrainState from_json(const nlohmann::json& st, const std::string& path);
};

// A NaN or Inf that a guard saw during training (in an env step or an update): thrown inside
// Trainer::run, which stops the run or rolls it back (train.on_nonfinite).
struct NonFinite {
  std::string what;
  long long step;
};
// throws NonFinite for a non-finite observation, achieved goal or reward of the step to `step`
void check_step_finite(const StepResult& r, long long step);

// Column names of metrics.csv, in order; runs with a learned high level (HRAC) append
// kManagerMetricColumns, and envs whose body can flip (EnvSpec::can_flip, the ants)
// rollout/flipped_rate and eval/flipped_rate. A resumed run keeps the columns its file's header
// names.
extern const std::vector<std::string> kMetricColumns;
extern const std::vector<std::string> kManagerMetricColumns;
// the columns a new run writes
std::vector<std::string> metric_columns(bool manager, bool can_flip);

// Records one metrics row at state s: the evaluation r, the codebook's use, the graph's size,
// the rollout statistics (which then start anew) and the time split.
void record_metrics(Logger& log, TrainState& s, const EvalResult& r, const VQStats& vq,
                    const GoalGraph& graph);

}  // namespace dgrl
