#include "agent/evaluator.h"

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "agent/clock.h"
#include "core/build_info.h"
#include "core/error.h"
#include "envs/registry.h"
#include "planning/geometry.h"
#include "planning/motion_planner.h"
#include "tuning/machine.h"

namespace dgrl {

std::unique_ptr<GoalEnv> build_env(const RunConfig& cfg) {
  EnvOptions o;
  o.maze_file = cfg.maze_file;
  o.protocol = cfg.env_protocol;
  return make_env(cfg.env, o);
}

bool uses_map(GeometryMode g) { return g == GeometryMode::kMap; }
bool uses_octomap(GeometryMode g) { return g == GeometryMode::kOctomap; }

std::string EvalResult::to_json() const {
  nlohmann::json j = {{"env", env},
                      {"high_level", high_level},
                      {"protocol", protocol},
                      {"protocol_name", protocol_name},
                      {"episodes", episodes},
                      {"success_rate", success_rate},
                      {"mean_steps", mean_steps},
                      {"mean_final_distance", mean_final_distance},
                      {"mean_return", mean_return},
                      {"replans_per_episode", replans_per_episode},
                      {"search_ms_per_decision", search_ms_per_decision},
                      {"searches", searches},
                      {"searches_limited", searches_limited},
                      {"edge_checks", edge_checks},
                      {"motion_plans", motion_plans},
                      {"edges_blocked", edges_blocked},
                      {"decision_ms_per_step", decision_ms_per_step},
                      {"path_ratio", path_ratio},
                      {"subgoal_distance", subgoal_distance},
                      {"geodesic", geodesic},
                      {"geometry", geometry},
                      {"eval_seed", eval_seed},
                      {"adaptation", adaptation},
                      {"stochastic", stochastic},
                      {"dgrl", build_version()},
                      {"cpu", cpu_description()}};
  if (can_flip) j["flipped_rate"] = flipped_rate;
  return j.dump(2);
}

Evaluator::Evaluator(const RunConfig& cfg, const EnvSpec& run_spec, const LowLevelAgent& agent,
                     ControllerFactory make_controller)
    : cfg_(cfg),
      obs_dim_(run_spec.obs_dim),
      goal_dim_(run_spec.goal_dim),
      agent_(agent),
      make_controller_(std::move(make_controller)) {}

EvalResult Evaluator::evaluate(const std::string& high_level, int episodes,
                               std::vector<EpisodeTrace>* traces, const StepHook& on_step,
                               const EvalOptions& options) {
  RunConfig ecfg = cfg_;
  const std::string& protocol = options.protocol;
  if (!protocol.empty()) ecfg.env_protocol = protocol;
  auto env = build_env(ecfg);
  if (env->spec().obs_dim != obs_dim_ || env->spec().goal_dim != goal_dim_)
    throw Error("protocol " + protocol + " of " + cfg_.env +
                " has other observation or goal sizes than the run's; choose another");
  // built now so that an unknown name or a missing manager fails before any episode
  auto hl = make_controller_(high_level);
  EvalResult r;
  r.env = cfg_.env;
  r.high_level = high_level;
  r.protocol = env->spec().protocol;
  r.protocol_name = ecfg.env_protocol.empty() ? "default" : ecfg.env_protocol;
  r.episodes = episodes;
  r.can_flip = env->spec().can_flip;
  r.eval_seed = options.seed >= 0 ? options.seed : eval_seed(cfg_);
  r.adaptation = options.adapt;
  r.stochastic = options.stochastic < 0 ? cfg_.train.eval_stochastic : options.stochastic == 1;
  r.geometry = enum_name(geometry_mode_names(), cfg_.planner.geometry);
  // the geodesic oracle sees the true walls (evaluation only; the agent never does)
  std::unique_ptr<Geometry> oracle;
  if (env->maze() && env->spec().goal_dim >= 2)
    oracle = maze_geometry(*env->maze(), cfg_.planner.geometry_radius);
  double ratio_sum = 0, geodesic_sum = 0, decision_s = 0, subgoal_sum = 0;
  int ratio_n = 0, geodesic_n = 0;
  const uint64_t base = derive_seed(static_cast<uint64_t>(r.eval_seed), "eval");
  // drawn only by sampled actions, from the evaluation's own stream
  Rng action_rng(derive_seed(static_cast<uint64_t>(r.eval_seed), "eval-actions"));
  const int ad = env->spec().act_dim;
  Vec action(ad);
  int successes = 0, flipped = 0;
  long long total_steps = 0;
  double total_dist = 0, total_return = 0;
  PlannerStats planner_total;  // summed over the episodes' high levels
  auto add_stats = [&](const HighLevelController& c) {
    if (const PlannerStats* ps = c.stats()) {
      planner_total.searches += ps->searches;
      planner_total.replans += ps->replans;
      planner_total.limited += ps->limited;
      planner_total.edge_checks += ps->edge_checks;
      planner_total.motion_plans += ps->motion_plans;
      planner_total.edges_blocked += ps->edges_blocked;
      planner_total.search_seconds += ps->search_seconds;
    }
  };
  for (int ep = 0; ep < episodes; ++ep) {
    // Seed once, then continue the stream: a seeded reset restarts a multi-task protocol's task
    // cycle, so episode i runs task i mod n.
    GoalObs obs = ep == 0 ? env->reset(base, ResetMode::kEval) : env->reset(ResetMode::kEval);
    // every episode from the same planner state, unless adapting (the first one is built above)
    if (ep > 0 && !options.adapt) {
      add_stats(*hl);
      hl = make_controller_(high_level);
    }
    hl->reset(obs);
    StepResult res;
    int t = 0;
    bool success = false;
    double dist = 0, path = 0, geodesic = 0;
    if (oracle) {
      const std::array<double, 2> a{obs.achieved_goal[0], obs.achieved_goal[1]},
          g{obs.desired_goal[0], obs.desired_goal[1]};
      const std::array<long long, 4> key{std::llround(2 * a[0]), std::llround(2 * a[1]),
                                         std::llround(2 * g[0]), std::llround(2 * g[1])};
      auto it = geodesic_cache_.find(key);
      if (it == geodesic_cache_.end())
        it = geodesic_cache_.emplace(key, geodesic_length(*oracle, a, g)).first;
      geodesic = it->second;
      if (geodesic > 0) {
        geodesic_sum += geodesic;
        ++geodesic_n;
      }
    }
    EpisodeTrace* trace = nullptr;
    long long searches_seen = 0;
    if (traces) {
      traces->emplace_back();
      trace = &traces->back();
      trace->start = obs.achieved_goal;
      trace->goal = obs.desired_goal;
      if (const PlannerStats* ps = hl->stats()) searches_seen = ps->searches;
    }
    while (true) {
      auto td = Clock::now();
      Subgoal sg = hl->subgoal(obs);
      decision_s += since(td);
      double d2 = 0;
      for (size_t k = 0; k < sg.goal.size() && k < obs.achieved_goal.size(); ++k)
        d2 += (sg.goal[k] - obs.achieved_goal[k]) * (sg.goal[k] - obs.achieved_goal[k]);
      subgoal_sum += std::sqrt(d2);
      if (trace && hl->stats() && hl->stats()->searches != searches_seen) {
        searches_seen = hl->stats()->searches;
        if (const std::vector<int>* plan = hl->plan(); plan && !plan->empty())
          trace->plans.push_back(*plan);
      }
      if (!r.stochastic ||
          !agent_.act_sample(obs.observation.data(), sg, action_rng, action.data()))
        agent_.act(obs.observation.data(), sg, action.data());
      res = env->step(action);
      total_return += res.reward;
      ++t;
      if (!success)
        path += std::hypot(res.obs.achieved_goal[0] - obs.achieved_goal[0],
                           res.obs.achieved_goal.size() > 1
                               ? res.obs.achieved_goal[1] - obs.achieved_goal[1]
                               : 0.0);
      obs = res.obs;
      dist = res.info.distance;
      if (res.info.is_success && !success && geodesic > 0) {
        ratio_sum += path / geodesic;
        ++ratio_n;
      }
      if (res.info.is_success) success = true;
      if (trace) trace->achieved.push_back(obs.achieved_goal);
      if (on_step) on_step(*env, sg, ep, t);
      if (res.terminated || res.truncated) break;
    }
    if (trace) {
      trace->success = success;
      trace->end_observation = obs.observation;
    }
    successes += success;
    flipped += res.info.flipped;
    total_steps += t;
    total_dist += dist;
  }
  r.success_rate = static_cast<double>(successes) / episodes;
  r.flipped_rate = static_cast<double>(flipped) / episodes;
  r.mean_steps = static_cast<double>(total_steps) / episodes;
  r.mean_final_distance = total_dist / episodes;
  r.mean_return = total_return / episodes;
  r.path_ratio = ratio_n ? ratio_sum / ratio_n : 0;
  r.geodesic = geodesic_n ? geodesic_sum / geodesic_n : 0;
  r.decision_ms_per_step = total_steps ? 1e3 * decision_s / total_steps : 0;
  r.subgoal_distance = total_steps ? subgoal_sum / total_steps : 0;
  if (hl->stats()) {
    add_stats(*hl);
    const PlannerStats& ps = planner_total;
    r.replans_per_episode = static_cast<double>(ps.replans) / episodes;
    r.search_ms_per_decision = ps.searches ? 1e3 * ps.search_seconds / ps.searches : 0;
    r.searches = ps.searches;
    r.searches_limited = ps.limited;
    r.edge_checks = ps.edge_checks;
    r.motion_plans = ps.motion_plans;
    r.edges_blocked = ps.edges_blocked;
  }
  return r;
}

std::string plans_jsonl(const GoalGraph& graph, const std::vector<EpisodeTrace>& traces) {
  std::string out;
  for (size_t i = 0; i < traces.size(); ++i) {
    const EpisodeTrace& tr = traces[i];
    nlohmann::json plans = nlohmann::json::array();
    for (const auto& plan : tr.plans) {
      nlohmann::json p = nlohmann::json::array();
      for (int n : plan)
        if (n >= 0 && n < graph.num_nodes())
          p.push_back(
              {{"node", n}, {"code", graph.node(n).code}, {"goal", graph.node(n).mean_goal}});
      plans.push_back(p);
    }
    // where the episode ended and how close it came: a failure's story without a picture
    const Vec& end = tr.achieved.empty() ? tr.start : tr.achieved.back();
    auto to_goal = [&](const Vec& a) {
      double d2 = 0;
      for (size_t k = 0; k < a.size() && k < tr.goal.size(); ++k)
        d2 += (a[k] - tr.goal[k]) * (a[k] - tr.goal[k]);
      return std::sqrt(d2);
    };
    double closest = to_goal(tr.start);
    for (const Vec& a : tr.achieved) closest = std::min(closest, to_goal(a));
    nlohmann::json line = {{"episode", i},
                           {"start", tr.start},
                           {"goal", tr.goal},
                           {"success", tr.success},
                           {"steps", tr.achieved.size()},
                           {"end", end},
                           {"closest_distance", closest},
                           {"end_observation", tr.end_observation},
                           {"plans", plans}};
    out += line.dump() + "\n";
  }
  return out;
}

}  // namespace dgrl
