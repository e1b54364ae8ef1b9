#pragma once
// The whole run configuration: every settings struct the agent wires together, with their
// defaults, and the schema that binds them to YAML keys (see configs/*.yaml and
// `dgrl train --help-config`).
#include <string>

#include "core/config.h"
#include "core/enum_names.h"
#include "graph/goal_graph.h"
#include "learning/hrac.h"
#include "learning/low_level.h"
#include "planning/graph_planner.h"

namespace dgrl {

// The settings that pick behaviour, parsed from their YAML words once at config load (the names
// tables below, also the `dgrl eval --high-level` words); product code compares the values.
// high_level: what the low level is asked to reach (agent/high_level.h)
enum class HighLevelKind { kGraph, kLearned, kNone, kRIS };
const EnumNames<HighLevelKind>& high_level_kinds();
const char* high_level_name(HighLevelKind kind);
// the label tables show: "Graph", "HRAC", "Flat", "RIS"
const char* high_level_display(HighLevelKind kind);
// throws dgrl::Error "high_level: unknown value 'x' (expected one of {graph, learned, none, ris})"
HighLevelKind parse_high_level(const std::string& name);

// train.update_schedule (see TrainSettings)
enum class UpdateScheduleKind { kStep, kEpisode };
const EnumNames<UpdateScheduleKind>& update_schedule_names();
// train.on_nonfinite (see TrainSettings)
enum class NonFiniteAction { kStop, kRollback };
const EnumNames<NonFiniteAction>& on_nonfinite_names();

struct TrainSettings {
  long long total_steps = 100000;  // environment steps of the whole run
  long long warmup_steps = 2000;   // uniform random actions, no updates, before learning starts
  double explore_noise = 0.2;      // std of Gaussian action noise while training
  double random_eps = 0.1;         // probability of a uniform random action while training
  double updates_per_step = 1.0;   // gradient updates per environment step
  bool end_on_success = true;      // training episodes end when the goal is reached
  long long eval_interval = 5000;  // environment steps between evaluations (one metrics row each)
  int eval_episodes = 10;          // episodes per periodic evaluation
  int final_eval_episodes = 50;    // episodes of the final evaluation
  // Seed of the evaluation stream (every periodic and final evaluation, and `dgrl eval` unless
  // --seed says otherwise); -1: kEvalSeedOffset + seed, which no training or tuning seed reaches.
  long long eval_seed = -1;
  // Evaluation actions sampled from a stochastic low level (SAC, RIS), as RIS's train_ant.py
  // evaluates; false: the policy's mean (deterministic). TD3 is deterministic either way.
  bool eval_stochastic = false;
  // When the low level (and HRAC's manager) are updated: "step", interleaved with the env steps
  // (updates_per_step after each; the manager every hrac.k steps), or "episode", all at the end of
  // each training episode (updates_per_step x its steps; the manager ceil(steps / k) x
  // updates_per_proposal times), as HRAC's train.py does.
  UpdateScheduleKind update_schedule = UpdateScheduleKind::kStep;
  long long checkpoint_interval = 10000;  // environment steps between checkpoints
  int keep_checkpoints = 2;               // newest checkpoints kept; older ones are deleted
  long long graph_interval = 2000;  // environment steps between goal-graph rebuilds from replay
  // What a NaN or Inf in an observation, a loss or a gradient does (it is caught at the step it
  // happens, before any optimizer uses it): "stop" ends the run with exit code 3, leaving the
  // last checkpoint as it was; "rollback" reloads the last checkpoint, reseeds the exploration
  // and sampling streams (so the same data does not come back) and goes on, at most
  // max_rollbacks times per run, then stops.
  NonFiniteAction on_nonfinite = NonFiniteAction::kStop;
  int max_rollbacks = 3;
  // Testing aid: poison the observation of this env step with a NaN, once per process (0: off).
  // It exercises the guard above with a real training loop.
  long long fault_nan_step = 0;
  // Compute threads of this run's updates (learning/threads.h): 1 leaves the other core to another
  // run; 2, for a run with the machine to itself, computes the twin critics and their targets on
  // two threads at once. Each product stays on one thread, so 2 gives 1's numbers bit for bit.
  int threads = 1;
};

// Evaluation seeds start here: training seeds must stay below it (validate() checks), so that the
// default evaluation stream of a run is never a stream any run trained or was tuned on.
constexpr long long kEvalSeedOffset = 1000000;

struct RunConfig {
  std::string env = "pointmaze-u";  // task name (see `dgrl envs`)
  std::string maze_file;            // override the task's maze file (empty: the task's own)
  std::string env_protocol;  // named protocol of the task (see `dgrl envs`); empty: its default
  long long seed = 0;        // drives env, sampling, networks and planner (< kEvalSeedOffset)
  // The training seeds on which this config's settings were chosen (tuned); a run whose seed is
  // among them is a tuning run, any other a test run (`dgrl compare` labels each). Empty: unknown.
  std::vector<int> tuning_seeds;
  // graph | learned (HRAC's manager) | none | ris (the episode goal, reporting RIS's pi_H)
  HighLevelKind high_level = HighLevelKind::kGraph;
  TrainSettings train;
  LowLevelSettings low;
  ReplaySettings replay;
  GraphSettings graph;
  PlannerSettings planner;
  HRACSettings hrac;  // the learned high level (high_level: learned)
};

// Binds every field of `cfg` to its dotted key, with ranges.
ConfigSchema make_schema(RunConfig* cfg);
// Loads a YAML file plus key=value overrides into a RunConfig (defaults for absent keys) and
// checks cross-field constraints; throws dgrl::Error naming the file and key.
// overrides_source names the overrides in errors (a sweep file's run, say).
RunConfig load_config(const std::string& path, const std::vector<std::string>& overrides,
                      const std::string& overrides_source = "command line");
// The resolved config as YAML (what the run directory keeps).
std::string config_to_yaml(const RunConfig& cfg);
void validate(const RunConfig& cfg, const std::string& source);
// The resolved evaluation seed of a config (train.eval_seed, or kEvalSeedOffset + seed).
long long eval_seed(const RunConfig& cfg);
// "tuning" when cfg.seed is one of cfg.tuning_seeds, "test" when it is not, "unknown" when the
// config names none.
std::string seed_role(const RunConfig& cfg);

}  // namespace dgrl
