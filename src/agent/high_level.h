#pragma once
// High-level controllers: what the low level is asked to reach at each step.
//   none:  the episode goal itself (the flat agent);
//   graph: the next code on a shortest path through the goal graph (planning/graph_planner.h);
//   learned: HRAC's manager (learning/hrac.h), a new relative subgoal every k steps.
#include <memory>
#include <string>

#include "core/goal_env.h"
#include "graph/goal_graph.h"
#include "learning/hrac.h"
#include "learning/low_level.h"
#include "planning/graph_planner.h"

namespace dgrl {

class HighLevelController {
 public:
  virtual ~HighLevelController() = default;
  virtual std::string name() const = 0;
  // new episode
  virtual void reset(const GoalObs& obs) = 0;
  // subgoal for the current observation
  virtual Subgoal subgoal(const GoalObs& obs) = 0;
  // Whether the step of the latest subgoal() is to be a random action instead of the low
  // level's: the graph planner's explore phase at the edge of the graph (explore_random_steps,
  // training only) or its recovery from a stall (recover_steps, training and evaluation).
  virtual bool act_at_random() const { return false; }
  // planner statistics, when the controller plans
  virtual const PlannerStats* stats() const { return nullptr; }
  // the current plan as graph-node indices, when the controller plans
  virtual const std::vector<int>* plan() const { return nullptr; }
  // Training only, after every env step: the action taken, the env reward, the next observation,
  // whether the task ended (success) and whether this was the episode's last step. A learned
  // high level records its data here.
  virtual void observe(const Vec& /*action*/, double /*reward*/, const GoalObs& /*next*/,
                       bool /*terminal*/, bool /*episode_end*/) {}
  // true when the controller learns from observe(), so it must see every training step
  // (random warm-up steps included)
  virtual bool learns() const { return false; }
};

class FlatController : public HighLevelController {
 public:
  std::string name() const override { return "none"; }
  void reset(const GoalObs&) override {}
  Subgoal subgoal(const GoalObs& obs) override;
};

class GraphController : public HighLevelController {
 public:
  // graph and agent must outlive the controller; the graph must not change during an episode
  // explore (training only, may be null) draws planner.explore_frontier's frontier episodes
  GraphController(const GoalGraph& graph, const LowLevelAgent& agent, PlannerSettings settings,
                  const Geometry* geometry = nullptr, Rng* explore = nullptr);
  std::string name() const override { return "graph"; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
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
// exploration noise and observe() sends each k-step segment and each episode's trajectory to the
// manager; without it (evaluation) proposals are deterministic and nothing is recorded.
class LearnedController : public HighLevelController {
 public:
  LearnedController(HRACManager& manager, Rng* explore);
  std::string name() const override { return "learned"; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
  void observe(const Vec& action, double reward, const GoalObs& next, bool terminal,
               bool episode_end) override;
  bool learns() const override { return explore_ != nullptr; }

 private:
  void flush();  // hands the open segment to the manager
  HRACManager& manager_;
  Rng* explore_;
  int t_ = 0;     // steps since the episode's start
  Vec target_;    // absolute subgoal being chased
  Vec last_obs_;  // observation the latest subgoal() saw (the one acted on)
  ManagerSegment seg_;
  std::vector<double> trajectory_;  // achieved goals of the episode (training)
  int trajectory_len_ = 0;
};

// name: "graph" | "learned" | "none"; throws dgrl::Error for anything else, or for "learned"
// without a manager. geometry (may be null) checks the graph planner's edges; explore (may be
// null) makes a learned high level train (see LearnedController).
std::unique_ptr<HighLevelController> make_high_level(
    const std::string& name, const GoalGraph& graph, const LowLevelAgent& agent,
    const PlannerSettings& settings, const Geometry* geometry = nullptr,
    HRACManager* manager = nullptr, Rng* explore = nullptr);

}  // namespace dgrl
