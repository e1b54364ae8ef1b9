#include "agent/high_level.h"

#include "core/error.h"

namespace dgrl {

Subgoal FlatController::subgoal(const GoalObs& obs) {
  Subgoal s;
  s.goal = obs.desired_goal;
  return s;
}

GraphController::GraphController(const GoalGraph& graph, const LowLevelAgent& agent,
                                 PlannerSettings settings, const Geometry* geometry, Rng* explore)
    : graph_(graph), agent_(agent), planner_(graph, std::move(settings)), explore_(explore) {
  planner_.set_geometry(geometry);
}

void GraphController::reset(const GoalObs& obs) {
  random_ = false;
  planner_.reset(agent_.encode(obs.desired_goal.data()), obs.desired_goal.data(), explore_);
}

Subgoal GraphController::subgoal(const GoalObs& obs) {
  PlannerDecision d =
      planner_.step(agent_.encode(obs.achieved_goal.data()), obs.achieved_goal.data());
  random_ = d.random;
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

LearnedController::LearnedController(HRACManager& manager, Rng* explore)
    : manager_(manager), explore_(explore) {}

void LearnedController::reset(const GoalObs& obs) {
  t_ = 0;
  seg_ = ManagerSegment();
  trajectory_.assign(obs.achieved_goal.begin(), obs.achieved_goal.end());
  trajectory_len_ = 1;
}

void LearnedController::flush() {
  if (explore_ && seg_.steps > 0) manager_.add_segment(seg_);
  seg_ = ManagerSegment();
}

Subgoal LearnedController::subgoal(const GoalObs& obs) {
  if (t_ % manager_.settings().k == 0) {
    flush();
    Vec rel = manager_.propose(obs.observation.data(), obs.desired_goal.data(), explore_);
    target_ = obs.achieved_goal;
    for (size_t i = 0; i < target_.size(); ++i) target_[i] += rel[i];
    seg_.obs0 = obs.observation;
    seg_.goal = obs.desired_goal;
    seg_.subgoal = rel;
    seg_.ag0 = obs.achieved_goal;
  }
  ++t_;
  last_obs_ = obs.observation;
  Subgoal s;
  s.goal = target_;
  return s;
}

void LearnedController::observe(const Vec& action, double reward, const GoalObs& next,
                                bool terminal, bool episode_end) {
  if (!explore_) return;
  seg_.obs.insert(seg_.obs.end(), last_obs_.begin(), last_obs_.end());
  seg_.actions.insert(seg_.actions.end(), action.begin(), action.end());
  seg_.reward += reward;
  seg_.terminal = terminal;
  seg_.ag_end = next.achieved_goal;
  seg_.obs_end = next.observation;
  ++seg_.steps;
  trajectory_.insert(trajectory_.end(), next.achieved_goal.begin(), next.achieved_goal.end());
  ++trajectory_len_;
  if (episode_end) {
    flush();
    manager_.add_trajectory(trajectory_, trajectory_len_);
    trajectory_.clear();
    trajectory_len_ = 0;
  }
}

std::unique_ptr<HighLevelController> make_high_level(
    const std::string& name, const GoalGraph& graph, const LowLevelAgent& agent,
    const PlannerSettings& settings, const Geometry* geometry, HRACManager* manager, Rng* explore) {
  if (name == "none") return std::make_unique<FlatController>();
  if (name == "graph")
    return std::make_unique<GraphController>(graph, agent, settings, geometry, explore);
  if (name == "learned") {
    if (!manager)
      throw Error(
          "high level 'learned': this run has no learned high level (it was trained with "
          "another high_level; train one with high_level=learned)");
    return std::make_unique<LearnedController>(*manager, explore);
  }
  throw Error("high_level: unknown value '" + name + "' (expected one of {graph, learned, none})");
}

}  // namespace dgrl
