#pragma once
// High levels: what the low level is asked to reach at each step, and how that choice learns.
//   none:    the episode goal itself (the flat agent);
//   graph:   the next code on a shortest path through the goal graph (planning/graph_planner.h);
//   learned: HRAC's manager (learning/hrac.h), a new relative subgoal every k steps.
// The trainer and the evaluator drive every kind through one lifecycle, so that neither knows
// which one runs: reset(obs) at an episode's start, subgoal(obs) before each step, observe(step)
// after each training step, update(tick, rng) at the schedule's points, metrics() for the log.
//
// RIS is not a kind here, on purpose: its high-level policy pi_H (learning/ris_agent.h) is a
// term of the low level's own loss. pi_H is trained inside RISAgent::update, by the low level's
// batch and optimizer step, and it never picks what the low level chases: RIS acts on the episode
// goal (or on the graph's subgoal) and uses pi_H's imagined subgoals only for the actor's target.
// An adapter over predict_subgoal() would be a new agent that chases pi_H's mean, not RIS, and
// its update() could not be separated from the learner's without moving code out of it.
#include <array>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/goal_env.h"
#include "graph/goal_graph.h"
#include "learning/hrac.h"
#include "learning/low_level.h"
#include "planning/graph_planner.h"

namespace dgrl {

// The high_level config value, parsed once; product code compares kinds, never strings.
enum class HighLevelKind { kGraph, kLearned, kNone };

// The names table: the config value (and `dgrl eval --high-level`) of each kind.
const std::array<std::pair<HighLevelKind, const char*>, 3>& high_level_kinds();
const char* high_level_name(HighLevelKind kind);
// throws dgrl::Error "high_level: unknown value 'x' (expected one of {graph, learned, none})"
HighLevelKind parse_high_level(const std::string& name);

// One training step as the high level sees it: the action taken, the env reward, the next
// observation, whether the task ended (success) and whether this was the episode's last step.
struct HighLevelStep {
  const Vec& action;
  double reward;
  const GoalObs& next;
  bool terminal;
  bool episode_end;
};

// Where in the training loop update() is called (agent/update_schedule.h decides when):
//   kStep: after env step `step` (train.update_schedule=step);
//   kEpisodeEnd: after an episode of `episode_steps` steps went to replay (=episode);
//   kBetweenEpisodes: between episodes, for work on a cadence of its own (adjacency training).
// The high level owns its cadence within these points (HRAC: every hrac.k steps).
struct UpdateTick {
  enum Point { kStep, kEpisodeEnd, kBetweenEpisodes } point = kStep;
  long long step = 0;
  int episode_steps = 0;
};

// What one update() call did. nonfinite names a NaN/Inf loss: the call stopped there and the
// caller throws NonFinite (agent/train_state.h).
struct HighLevelUpdate {
  int updates = 0;         // manager TD3 update calls made (no-ops before hrac.batch_size data)
  bool adjacency = false;  // whether its adjacency network was trained
  ManagerStats stats;      // after the last of them (the adjacency loss alone when only that ran)
  std::string nonfinite;
};

class HighLevel {
 public:
  virtual ~HighLevel() = default;
  virtual HighLevelKind kind() const = 0;
  std::string name() const { return high_level_name(kind()); }
  // new episode
  virtual void reset(const GoalObs& obs) = 0;
  // subgoal for the current observation
  virtual Subgoal subgoal(const GoalObs& obs) = 0;
  // Training only, after every env step. A learned high level records its data here.
  virtual void observe(const HighLevelStep& /*step*/) {}
  // Training only: the high level's own learning at this point of the loop (none by default:
  // the graph is rebuilt by the trainer's graph builder, as it is shared with the evaluator).
  virtual HighLevelUpdate update(const UpdateTick& /*tick*/, Rng& /*rng*/) { return {}; }
  // named values for the logger (Logger::record), as of now
  virtual std::vector<std::pair<std::string, double>> metrics() const { return {}; }
  // true when the high level learns from observe(), so it must see every training step
  // (random warm-up steps included)
  virtual bool learns() const { return false; }
  // Whether the step of the latest subgoal() is to be a random action instead of the low
  // level's: the graph planner's explore phase at the edge of the graph (explore_random_steps,
  // training only) or its recovery from a stall (recover_steps, training and evaluation).
  virtual bool act_at_random() const { return false; }
  // planner statistics and the current plan (graph-node indices), when the high level plans
  virtual const PlannerStats* stats() const { return nullptr; }
  virtual const std::vector<int>* plan() const { return nullptr; }
};

// the name callers outside agent/ (evaluator, Python module, CLI) were written against
using HighLevelController = HighLevel;

class FlatController : public HighLevel {
 public:
  HighLevelKind kind() const override { return HighLevelKind::kNone; }
  void reset(const GoalObs&) override {}
  Subgoal subgoal(const GoalObs& obs) override;
};

class GraphController : public HighLevel {
 public:
  // graph and agent must outlive the controller; the graph must not change during an episode
  // explore (training only, may be null) draws planner.explore_frontier's frontier episodes
  GraphController(const GoalGraph& graph, const LowLevelAgent& agent, PlannerSettings settings,
                  const Geometry* geometry = nullptr, Rng* explore = nullptr);
  HighLevelKind kind() const override { return HighLevelKind::kGraph; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
  std::vector<std::pair<std::string, double>> metrics() const override;
  bool act_at_random() const override { return random_; }
  const PlannerStats* stats() const override { return &planner_.stats(); }
  const std::vector<int>* plan() const override { return &planner_.path(); }
  const GraphPlanner& planner() const { return planner_; }

 private:
  const GoalGraph& graph_;
  const LowLevelAgent& agent_;
  GraphPlanner planner_;
  Rng* explore_;
  bool random_ = false;
};

// HRAC's manager as the high level. Every k steps it proposes a subgoal relative to the achieved
// goal, which the low level chases as the absolute goal ag + g for the next k steps (HIRO's goal
// transition keeps ag + g fixed). With explore (training) the proposals get the manager's
// exploration noise, observe() sends each k-step segment and each episode's trajectory to the
// manager, and update() trains it: hrac.updates_per_proposal TD3 updates every hrac.k steps (or
// ceil(steps / k) proposals' worth at an episode's end) and the adjacency network when it is due.
// Without explore (evaluation) proposals are deterministic and nothing is recorded or trained.
class LearnedController : public HighLevel {
 public:
  // low: the low level the manager's off-policy correction relabels with
  LearnedController(HRACManager& manager, const LowLevelAgent& low, Rng* explore);
  HighLevelKind kind() const override { return HighLevelKind::kLearned; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
  void observe(const HighLevelStep& step) override;
  HighLevelUpdate update(const UpdateTick& tick, Rng& rng) override;
  std::vector<std::pair<std::string, double>> metrics() const override;
  bool learns() const override { return explore_ != nullptr; }

 private:
  void flush();                                       // hands the open segment to the manager
  void train(int n, Rng& rng, HighLevelUpdate& out);  // n TD3 updates, stopping at a NaN
  HRACManager& manager_;
  const LowLevelAgent& low_;
  Rng* explore_;
  int t_ = 0;     // steps since the episode's start
  Vec target_;    // absolute subgoal being chased
  Vec last_obs_;  // observation the latest subgoal() saw (the one acted on)
  ManagerSegment seg_;
  std::vector<double> trajectory_;  // achieved goals of the episode (training)
  int trajectory_len_ = 0;
  ManagerStats last_;  // the latest update's, for metrics()
};

// The registry: the high level of `kind` over these parts. Throws dgrl::Error for kLearned
// without a manager. geometry (may be null) checks the graph planner's edges; explore (may be
// null) makes the high level train (see GraphController and LearnedController).
std::unique_ptr<HighLevel> make_high_level(HighLevelKind kind, const GoalGraph& graph,
                                           const LowLevelAgent& agent,
                                           const PlannerSettings& settings,
                                           const Geometry* geometry = nullptr,
                                           HRACManager* manager = nullptr, Rng* explore = nullptr);
// the same by name (parse_high_level's error for an unknown one)
std::unique_ptr<HighLevel> make_high_level(const std::string& name, const GoalGraph& graph,
                                           const LowLevelAgent& agent,
                                           const PlannerSettings& settings,
                                           const Geometry* geometry = nullptr,
                                           HRACManager* manager = nullptr, Rng* explore = nullptr);

}  // namespace dgrl
