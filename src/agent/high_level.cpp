#include "agent/high_level.h"

#include <cmath>

#include "core/error.h"

namespace dgrl {

std::unique_ptr<HighLevel> HighLevel::for_evaluation(const HighLevelParts& parts) const {
  // a kind that learns nothing is built anew: over the planner settings and geometry of now
  HighLevelParts p = parts;
  p.explore = nullptr;
  return make_high_level(kind(), p);
}

Subgoal FlatController::subgoal(const GoalObs& obs) {
  Subgoal s;
  s.goal = obs.desired_goal;
  return s;
}

GraphController::GraphController(const GoalGraph& graph, const GoalQuantizer& quantizer,
                                 PlannerSettings settings, const Geometry* geometry)
    : graph_(graph), quantizer_(quantizer) {
  planner_.emplace(graph, std::move(settings));
  planner_->set_geometry(geometry);
}

void GraphController::restart(const HighLevelParts& parts) {
  planner_.reset();  // the old planner refers to graph_, which is rebuilt in place
  planner_.emplace(graph_, *parts.planner);
  planner_->set_geometry(parts.geometry);
}

void GraphController::reset(const GoalObs& obs) {
  planner_->reset(quantizer_.encode(obs.desired_goal.data()), obs.desired_goal.data());
}

Subgoal GraphController::subgoal(const GoalObs& obs) {
  PlannerDecision d =
      planner_->step(quantizer_.encode(obs.achieved_goal.data()), obs.achieved_goal.data());
  Subgoal s;
  if (d.use_goal) {
    s.goal = obs.desired_goal;
    return s;
  }
  const GraphNode& n = graph_.node(d.node);
  s.is_code = true;
  s.code = n.code;
  s.goal = n.mean_goal;
  const double step = planner_->settings().waypoint_step;
  if (step > 0) {
    double d2 = 0;
    for (size_t k = 0; k < s.goal.size(); ++k) {
      const double e = s.goal[k] - obs.achieved_goal[k];
      d2 += e * e;
    }
    const double d = std::sqrt(d2);
    if (d > step)
      for (size_t k = 0; k < s.goal.size(); ++k)
        s.goal[k] = obs.achieved_goal[k] + (s.goal[k] - obs.achieved_goal[k]) * (step / d);
  }
  return s;
}

std::vector<std::pair<std::string, double>> GraphController::metrics() const {
  const PlannerStats& p = planner_->stats();
  return {{"plan/searches", static_cast<double>(p.searches)},
          {"plan/replans", static_cast<double>(p.replans)},
          {"plan/failures", static_cast<double>(p.failures)},
          {"plan/edges_blocked", static_cast<double>(p.edges_blocked)}};
}

LearnedController::LearnedController(std::unique_ptr<HRACManager> manager, const LowLevelAgent& low,
                                     Rng* explore)
    : owned_(std::move(manager)), manager_(*owned_), low_(low), explore_(explore) {}

// const_cast: a view has no explore_, and every method that changes the manager is behind it
LearnedController::LearnedController(const HRACManager& manager, const LowLevelAgent& low)
    : manager_(const_cast<HRACManager&>(manager)), low_(low), explore_(nullptr) {}

void LearnedController::save(Checkpoint& ck) const { ck.sections["manager"] = manager_.save(); }

void LearnedController::save_policy(Checkpoint& ck) const {
  ck.sections["manager"] = manager_.save_policy();
}

void LearnedController::load(const Checkpoint& ck, const std::string& path) {
  auto it = ck.sections.find("manager");
  if (it == ck.sections.end())
    throw Error(path + ": checkpoint has no 'manager' section (high_level=learned)");
  manager_.load(it->second, path);
}

std::unique_ptr<HighLevel> LearnedController::for_evaluation(const HighLevelParts&) const {
  return std::make_unique<LearnedController>(manager_, low_);
}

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
    Vec rel = manager_.propose(obs.observation.data(), obs.desired_goal.data(),
                               obs.achieved_goal.data(), explore_);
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

RISHighLevel::RISHighLevel(const LowLevelAgent& low)
    : ris_([&]() -> const RISAgent& {
        const auto* r = dynamic_cast<const RISAgent*>(&low);
        if (!r || low.settings().algo != LowLevelAlgo::kRIS)
          throw Error(
              "high level 'ris': it reports RIS's subgoal policy, and this run's low level is " +
              std::string(enum_name(low_level_algos(), low.settings().algo)) +
              " (train one with low.algo=ris, or evaluate with --high-level none)");
        return *r;
      }()) {}

void RISHighLevel::reset(const GoalObs&) {
  imagined_.clear();
  last_distance_ = sum_distance_ = 0;
  steps_ = 0;
}

Subgoal RISHighLevel::subgoal(const GoalObs& obs) {
  imagined_ = ris_.predict_subgoal(obs.observation.data(), obs.desired_goal.data());
  double d2 = 0;
  for (size_t i = 0; i < imagined_.size(); ++i) {
    const double d = imagined_[i] - obs.achieved_goal[i];
    d2 += d * d;
  }
  last_distance_ = std::sqrt(d2);
  sum_distance_ += last_distance_;
  ++steps_;
  Subgoal s;
  s.goal = obs.desired_goal;  // RIS acts on the goal; pi_H only shapes its actor's loss
  return s;
}

std::vector<std::pair<std::string, double>> RISHighLevel::metrics() const {
  return {{"ris/subgoal_distance", last_distance_},
          {"ris/subgoal_distance_mean", steps_ > 0 ? sum_distance_ / steps_ : 0.0}};
}

namespace {
void need(const void* part, const char* what, HighLevelKind kind) {
  if (!part)
    throw Error(std::string("high level '") + high_level_name(kind) + "': built without " + what);
}
}  // namespace

std::unique_ptr<HighLevel> make_high_level(HighLevelKind kind, const HighLevelParts& parts) {
  need(parts.agent, "a low level", kind);
  switch (kind) {
    case HighLevelKind::kNone:
      return std::make_unique<FlatController>();
    case HighLevelKind::kGraph:
      need(parts.graph, "a goal graph", kind);
      need(parts.planner, "planner settings", kind);
      need(parts.quantizer, "a goal quantizer", kind);
      return std::make_unique<GraphController>(*parts.graph, *parts.quantizer, *parts.planner,
                                               parts.geometry);
    case HighLevelKind::kLearned:
      need(parts.spec, "an env spec", kind);
      need(parts.hrac, "hrac settings", kind);
      return std::make_unique<LearnedController>(
          std::make_unique<HRACManager>(*parts.spec, *parts.hrac, parts.seed), *parts.agent,
          parts.explore);
    case HighLevelKind::kRIS:
      return std::make_unique<RISHighLevel>(*parts.agent);
  }
  throw Error("high_level: unknown kind " + std::to_string(static_cast<int>(kind)));
}

std::unique_ptr<HighLevel> make_evaluation_high_level(HighLevelKind kind,
                                                      const HighLevelParts& parts,
                                                      const HighLevel* trained) {
  HighLevelParts p = parts;
  p.explore = nullptr;
  if (trained && trained->kind() == kind) return trained->for_evaluation(p);
  if (kind == HighLevelKind::kLearned)
    throw Error(
        "high level 'learned': this run has no learned high level (it was trained with "
        "another high_level; train one with high_level=learned)");
  return make_high_level(kind, p);
}

}  // namespace dgrl
