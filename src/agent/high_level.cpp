#include "agent/high_level.h"

#include "core/error.h"

namespace dgrl {

Subgoal FlatController::subgoal(const GoalObs& obs) {
  Subgoal s;
  s.goal = obs.desired_goal;
  return s;
}

GraphController::GraphController(const GoalGraph& graph, const LowLevelAgent& agent,
                                 PlannerSettings settings, const Geometry* geometry)
    : graph_(graph), agent_(agent), planner_(graph, std::move(settings)) {
  planner_.set_geometry(geometry);
}

void GraphController::reset(const GoalObs& obs) {
  planner_.reset(agent_.encode(obs.desired_goal.data()), obs.desired_goal.data());
}

Subgoal GraphController::subgoal(const GoalObs& obs) {
  PlannerDecision d =
      planner_.step(agent_.encode(obs.achieved_goal.data()), obs.achieved_goal.data());
  Subgoal s;
  if (d.use_goal) {
    s.goal = obs.desired_goal;
    return s;
  }
  const GraphNode& n = graph_.node(d.node);
  s.is_code = true;
  s.code = n.code;
  s.goal = n.mean_goal;
  return s;
}

std::unique_ptr<HighLevelController> make_high_level(const std::string& name,
                                                     const GoalGraph& graph,
                                                     const LowLevelAgent& agent,
                                                     const PlannerSettings& settings,
                                                     const Geometry* geometry) {
  if (name == "none") return std::make_unique<FlatController>();
  if (name == "graph") return std::make_unique<GraphController>(graph, agent, settings, geometry);
  throw Error("high_level: unknown value '" + name + "' (expected one of {graph, none})");
}

}  // namespace dgrl
