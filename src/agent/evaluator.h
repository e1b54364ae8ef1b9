#pragma once
// The evaluation protocol, apart from training: `episodes` episodes from the env's evaluation
// start/goal (ResetMode::kEval; the eval env is seeded once with derive_seed(S, "eval") for the
// evaluation seed S, see EvalOptions, so episode i runs task i mod n of a multi-task protocol),
// deterministic low-level actions (or sampled ones, train.eval_stochastic, as RIS evaluates),
// each episode starting from a fresh high level (no pruned edge or other planner state carries
// over from an earlier episode unless EvalOptions::adapt), each ending at success or at the time
// limit. success_rate = successful episodes / episodes; mean_steps = mean episode length over all
// episodes. Path quality (tasks with a maze): path_ratio = mean over successful episodes of
// (goal-space path length up to the success) / (the OMPL geodesic from the episode's start to
// its goal, planning/motion_planner.h), so 1 is optimal; 0 when no episode succeeded.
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
#include "learning/low_level.h"

namespace dgrl {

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
  // of those, searches stopped by planner.max_expansions without a path: the
  // agent chased the raw goal meanwhile (a graph too large for the budget)
  long long searches_limited = 0;
  // what the geometry did (planner.geometry map | octomap; all 0 with none): path edges checked,
  // of those the ones whose straight segment was blocked and went to OMPL, and the ones rejected.
  // An ablation whose geometry blocked nothing can say so instead of only matching numbers.
  long long edge_checks = 0;
  long long motion_plans = 0;
  long long edges_blocked = 0;
  std::string to_json() const;
};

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

// One evaluation episode as it happened, for pictures and reports.
struct EpisodeTrace {
  Vec start, goal;                      // achieved goal at reset, desired goal
  std::vector<Vec> achieved;            // achieved goal after each step (start not repeated)
  Vec end_observation;                  // the full observation where the episode ended
  std::vector<std::vector<int>> plans;  // graph-node paths of each successful search, in order
  bool success = false;
};

// Runs evaluations of one run's low level under any high level. It refers to the run's config
// (whose planner settings an evaluation may change) and low level, so it must not outlive them.
class Evaluator {
 public:
  // builds the high level `name` over the run's state (Trainer::make_controller)
  using ControllerFactory =
      std::function<std::unique_ptr<HighLevelController>(const std::string& name)>;
  // on_step: called after every env step with the evaluation env (e.g. to render it) and the
  // subgoal that was chased
  using StepHook = std::function<void(GoalEnv& env, const Subgoal& subgoal, int episode, int t)>;

  Evaluator(const RunConfig& cfg, const EnvSpec& run_spec, const LowLevelAgent& agent,
            ControllerFactory make_controller);
  // traces, if given, receives one EpisodeTrace per episode
  EvalResult evaluate(const std::string& high_level, int episodes,
                      std::vector<EpisodeTrace>* traces = nullptr, const StepHook& on_step = {},
                      const EvalOptions& options = {});

 private:
  const RunConfig& cfg_;
  int obs_dim_, goal_dim_;  // the run's, which another protocol must keep
  const LowLevelAgent& agent_;
  ControllerFactory make_controller_;
  // OMPL geodesics of evaluation tasks, by start and goal rounded to 0.5 (eval starts differ by
  // their small noise only), so periodic evaluations plan each task once
  std::map<std::array<long long, 4>, double> geodesic_cache_;
};

// One JSON line per traced episode: start, goal, success, steps, end (the last achieved goal),
// closest_distance (the least distance to the goal over the episode), end_observation (the
// whole last observation: an ant's torso height and orientation tell a flip from a stall), and
// each plan as [{node, code, goal}, ...] over `graph` (what RUN_DIR/plans.jsonl holds).
std::string plans_jsonl(const GoalGraph& graph, const std::vector<EpisodeTrace>& traces);

// The env a run trains on (its task, maze file and protocol).
std::unique_ptr<GoalEnv> build_env(const RunConfig& cfg);
// whether planner.geometry names the task's walls (map) or an OctoMap learned from replay
bool uses_map(GeometryMode geometry);
bool uses_octomap(GeometryMode geometry);

}  // namespace dgrl
