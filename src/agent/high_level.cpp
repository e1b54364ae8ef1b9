#include "agent/high_level.h"

#include "core/error.h"

namespace dgrl {

const std::array<std::pair<HighLevelKind, const char*>, 3>& high_level_kinds() {
  static const std::array<std::pair<HighLevelKind, const char*>, 3> kinds = {
      {{HighLevelKind::kGraph, "graph"},
       {HighLevelKind::kLearned, "learned"},
       {HighLevelKind::kNone, "none"}}};
  return kinds;
}

const char* high_level_name(HighLevelKind kind) {
  for (const auto& [k, name] : high_level_kinds())
    if (k == kind) return name;
  throw Error("high_level: no name for kind " + std::to_string(static_cast<int>(kind)));
}

HighLevelKind parse_high_level(const std::string& name) {
  std::string valid;
  for (const auto& [k, n] : high_level_kinds()) {
    if (name == n) return k;
    valid += (valid.empty() ? "" : ", ") + std::string(n);
  }
  throw Error("high_level: unknown value '" + name + "' (expected one of {" + valid + "})");
}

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

std::vector<std::pair<std::string, double>> GraphController::metrics() const {
  const PlannerStats& p = planner_.stats();
  return {{"plan/searches", static_cast<double>(p.searches)},
          {"plan/replans", static_cast<double>(p.replans)},
          {"plan/failures", static_cast<double>(p.failures)},
          {"plan/edges_blocked", static_cast<double>(p.edges_blocked)},
          {"plan/random_steps", static_cast<double>(p.random_steps)}};
}

LearnedController::LearnedController(HRACManager& manager, const LowLevelAgent& low, Rng* explore)
    : manager_(manager), low_(low), explore_(explore) {}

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

void LearnedController::observe(const HighLevelStep& step) {
  if (!explore_) return;
  seg_.obs.insert(seg_.obs.end(), last_obs_.begin(), last_obs_.end());
  seg_.actions.insert(seg_.actions.end(), step.action.begin(), step.action.end());
  seg_.reward += step.reward;
  seg_.terminal = step.terminal;
  seg_.ag_end = step.next.achieved_goal;
  seg_.obs_end = step.next.observation;
  ++seg_.steps;
  const Vec& ag = step.next.achieved_goal;
  trajectory_.insert(trajectory_.end(), ag.begin(), ag.end());
  ++trajectory_len_;
  if (step.episode_end) {
    flush();
    manager_.add_trajectory(trajectory_, trajectory_len_);
    trajectory_.clear();
    trajectory_len_ = 0;
  }
}

void LearnedController::train(int n, Rng& rng, HighLevelUpdate& out) {
  for (int u = 0; u < n; ++u) {
    const ManagerStats ms = manager_.update(low_, rng);
    if (!ms.nonfinite.empty()) {
      out.nonfinite = ms.nonfinite + " in manager update " + std::to_string(manager_.updates() + 1);
      return;
    }
    out.stats = last_ = ms;
    ++out.updates;
  }
}

HighLevelUpdate LearnedController::update(const UpdateTick& tick, Rng& rng) {
  HighLevelUpdate out;
  if (!explore_) return out;  // an evaluation's high level does not train
  const HRACSettings& h = manager_.settings();
  switch (tick.point) {
    case UpdateTick::kStep:
      if (tick.step % h.k == 0) train(h.updates_per_proposal, rng, out);
      break;
    case UpdateTick::kEpisodeEnd:
      train(((tick.episode_steps + h.k - 1) / h.k) * h.updates_per_proposal, rng, out);
      break;
    case UpdateTick::kBetweenEpisodes: {
      if (!manager_.adjacency_due()) break;
      const ManagerStats as = manager_.train_adjacency(rng);
      if (!as.nonfinite.empty()) {
        out.nonfinite = as.nonfinite;
        break;
      }
      out.adjacency = true;
      out.stats.adjacency_loss = last_.adjacency_loss = as.adjacency_loss;
      break;
    }
  }
  return out;
}

std::vector<std::pair<std::string, double>> LearnedController::metrics() const {
  return {{"hl/critic_loss", last_.critic_loss},
          {"hl/actor_loss", last_.actor_loss},
          {"hl/adjacency_constraint", last_.adj_loss},
          {"hl/correction_kept", last_.correction_kept},
          {"hl/adjacency_loss", last_.adjacency_loss}};
}

std::unique_ptr<HighLevel> make_high_level(HighLevelKind kind, const GoalGraph& graph,
                                           const LowLevelAgent& agent,
                                           const PlannerSettings& settings,
                                           const Geometry* geometry, HRACManager* manager,
                                           Rng* explore) {
  switch (kind) {
    case HighLevelKind::kNone:
      return std::make_unique<FlatController>();
    case HighLevelKind::kGraph:
      return std::make_unique<GraphController>(graph, agent, settings, geometry, explore);
    case HighLevelKind::kLearned:
      if (!manager)
        throw Error(
            "high level 'learned': this run has no learned high level (it was trained with "
            "another high_level; train one with high_level=learned)");
      return std::make_unique<LearnedController>(*manager, agent, explore);
  }
  throw Error("high_level: unknown kind " + std::to_string(static_cast<int>(kind)));
}

std::unique_ptr<HighLevel> make_high_level(const std::string& name, const GoalGraph& graph,
                                           const LowLevelAgent& agent,
                                           const PlannerSettings& settings,
                                           const Geometry* geometry, HRACManager* manager,
                                           Rng* explore) {
  return make_high_level(parse_high_level(name), graph, agent, settings, geometry, manager,
                         explore);
}

}  // namespace dgrl
