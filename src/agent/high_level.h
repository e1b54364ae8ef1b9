#pragma once
// High-level controllers: what the low level is asked to reach at each step.
//   none:  the episode goal itself (the flat agent);
//   graph: the next code on a shortest path through the goal graph (planning/graph_planner.h).
#include <memory>
#include <string>

#include "core/goal_env.h"
#include "graph/goal_graph.h"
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
  // planner statistics, when the controller plans
  virtual const PlannerStats* stats() const { return nullptr; }
  // the current plan as graph-node indices, when the controller plans
  virtual const std::vector<int>* plan() const { return nullptr; }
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
  GraphController(const GoalGraph& graph, const LowLevelAgent& agent, PlannerSettings settings,
                  const Geometry* geometry = nullptr);
  std::string name() const override { return "graph"; }
  void reset(const GoalObs& obs) override;
  Subgoal subgoal(const GoalObs& obs) override;
  const PlannerStats* stats() const override { return &planner_.stats(); }
  const std::vector<int>* plan() const override { return &planner_.path(); }
  const GraphPlanner& planner() const { return planner_; }

 private:
  const GoalGraph& graph_;
  const LowLevelAgent& agent_;
  GraphPlanner planner_;
};

// name: "graph" | "none"; throws dgrl::Error for anything else. geometry (may be null) checks the
// graph planner's edges.
std::unique_ptr<HighLevelController> make_high_level(const std::string& name,
                                                     const GoalGraph& graph,
                                                     const LowLevelAgent& agent,
                                                     const PlannerSettings& settings,
                                                     const Geometry* geometry = nullptr);

}  // namespace dgrl
