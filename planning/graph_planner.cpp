#include "planning/graph_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "planning/motion_planner.h"

namespace dgrl {

GraphPlanner::GraphPlanner(const GoalGraph& graph, PlannerSettings settings)
    : graph_(graph), settings_(std::move(settings)) {
  if (settings_.search != "astar" && settings_.search != "dijkstra")
    throw Error("planner.search: unknown value '" + settings_.search +
                "' (expected one of {astar, dijkstra})");
  if (settings_.max_expansions < 0) throw Error("planner.max_expansions: must be >= 0");
  const std::string& g = settings_.geometry;
  if (g != "none" && g != "map" && g != "octomap" && g != "maze" && g != "occupancy")
    throw Error("planner.geometry: unknown value '" + g +
                "' (expected one of {none, map, octomap}; maze and occupancy are older names)");
  if (!(settings_.time_limit_ms >= 0)) throw Error("planner.time_limit_ms: must be >= 0");
  if (!(settings_.explore_frontier >= 0 && settings_.explore_frontier <= 1))
    throw Error("planner.explore_frontier: must be in [0, 1]");
  if (!(settings_.frontier_radius > 0)) throw Error("planner.frontier_radius: must be > 0");
  if (!(settings_.frontier_reach > 0)) throw Error("planner.frontier_reach: must be > 0");
  if (settings_.explore_random_steps < 0) throw Error("planner.explore_random_steps: must be >= 0");
  if (settings_.recover_steps < 0) throw Error("planner.recover_steps: must be >= 0");
  if (!(settings_.reach_radius >= 0)) throw Error("planner.reach_radius: must be >= 0");
}

namespace {

// A node drawn with probability proportional to 1 / (visits of every node whose prototype lies
// within `radius` of its own, itself included): the density of what replay reached around it.
// A node's own visits alone would not do: codes cover cells of very different sizes, and on
// AntMaze the rarest codes were small cells in the middle of the explored region.
// With center != null only nodes whose prototype lies within `reach` of it, other than `skip`,
// can be drawn; -1 when none can.
int draw_frontier_node(const GoalGraph& graph, double radius, Rng& rng,
                       const double* center = nullptr, double reach = 0, int skip = -1) {
  const int n = graph.num_nodes();
  std::vector<double> w(n, 0.0);
  double total = 0;
  for (int i = 0; i < n; ++i) {
    const auto& a = graph.node(i).mean_goal;
    if (center) {
      double d2 = 0;
      for (size_t k = 0; k < a.size(); ++k) d2 += (a[k] - center[k]) * (a[k] - center[k]);
      if (i == skip || d2 > reach * reach) continue;
    }
    double near = 0;
    for (int j = 0; j < n; ++j) {
      const auto& b = graph.node(j).mean_goal;
      double d2 = 0;
      for (size_t k = 0; k < a.size(); ++k) d2 += (a[k] - b[k]) * (a[k] - b[k]);
      if (d2 <= radius * radius) near += static_cast<double>(graph.node(j).visits);
    }
    w[i] = 1.0 / std::max(1.0, near);
    total += w[i];
  }
  if (!(total > 0)) return -1;
  double u = rng.uniform() * total;
  int last = -1;
  for (int i = 0; i < n; ++i) {
    if (w[i] <= 0) continue;
    last = i;
    u -= w[i];
    if (u < 0) return i;
  }
  return last;
}

// whether a (goal_dim values) lies within r of b
bool within(const std::vector<double>& a, const double* b, double r) {
  double d2 = 0;
  for (size_t k = 0; k < a.size(); ++k) d2 += (a[k] - b[k]) * (a[k] - b[k]);
  return d2 <= r * r;
}

}  // namespace

void GraphPlanner::reset(const CodeTuple& goal_code, const double* goal, Rng* explore) {
  path_.clear();
  prefix_cost_.clear();
  progress_ = 0;
  since_progress_ = 0;
  planned_this_episode_ = false;
  goal_node_ = -1;
  exploring_ = false;
  goal_beyond_ = false;
  random_left_ = 0;
  random_done_ = false;
  hop_after_random_ = false;
  recover_left_ = 0;
  recovered_ = false;
  recover_node_ = -1;
  last_node_ = -1;
  goal_node_reached_ = false;
  explore_ = explore;
  // the graph may have been rebuilt since the last episode: edge verdicts start over
  blocked_.assign(graph_.num_edges(), 0);
  edge_state_.assign(graph_.num_edges(), 0);
  failures_.resize(graph_.num_edges(), 0);
  if (settings_.prune_after > 0)
    for (int e = 0; e < graph_.num_edges(); ++e)
      if (failures_[e] >= settings_.prune_after) blocked_[e] = 1;
  if (graph_.num_nodes() < settings_.min_nodes) return;
  // the draw happens only when the option is on, so runs without it keep their random streams
  if (explore && settings_.explore_frontier > 0 &&
      explore->uniform() < settings_.explore_frontier) {
    goal_node_ = draw_frontier_node(graph_, settings_.frontier_radius, *explore);
    exploring_ = true;
    ++stats_.frontier_episodes;
    return;
  }
  goal_node_ = graph_.find(goal_code);
  if (goal_node_ < 0) goal_node_ = graph_.nearest_node(goal);
  if (goal_node_ >= 0 && (settings_.explore_random_steps > 0 || settings_.reach_goal_node))
    goal_beyond_ = !within(graph_.node(goal_node_).mean_goal, goal, settings_.frontier_radius);
}

void GraphPlanner::plan(int from) {
  auto t0 = std::chrono::steady_clock::now();
  SearchLimits limits;
  limits.max_expansions = settings_.max_expansions;
  limits.time_limit_s = settings_.time_limit_ms / 1000.0;
  limits.blocked = &blocked_;
  if (!index_ || !index_->current(graph_)) index_.emplace(graph_);
  const double scale = settings_.search == "astar" ? index_->heuristic_scale() : 0.0;
  PlanResult r = index_->search(from, goal_node_, scale, limits);
  // blocking edges only raises costs, so the heuristic stays admissible on the re-searches
  for (int k = 0; r && geometry_ && k < settings_.max_geometry_replans; ++k) {
    int bad = first_rejected_edge(r.path);
    if (bad < 0) break;
    blocked_[graph_.find_edge(r.path[bad], r.path[bad + 1])] = 1;
    r = index_->search(from, goal_node_, scale, limits);
    stats_.expanded += r.expanded;
  }
  if (r && geometry_ && first_rejected_edge(r.path) >= 0) r = PlanResult{};
  stats_.search_seconds +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++stats_.searches;
  if (planned_this_episode_) ++stats_.replans;
  planned_this_episode_ = true;
  stats_.expanded += r.expanded;
  path_.clear();
  prefix_cost_.clear();
  progress_ = 0;
  since_progress_ = 0;
  last_status_ = r.status;
  if (!r) {
    ++stats_.failures;
    stats_.limited += r.status == SearchStatus::kLimitReached;
    return;
  }
  path_ = r.path;
  prefix_cost_.assign(path_.size(), 0.0);
  for (size_t i = 1; i < path_.size(); ++i) {
    int e = graph_.find_edge(path_[i - 1], path_[i]);
    prefix_cost_[i] = prefix_cost_[i - 1] + graph_.edge(e).cost;
  }
}

int GraphPlanner::first_rejected_edge(const std::vector<int>& path) {
  if (edge_state_.size() < static_cast<size_t>(graph_.num_edges())) {
    edge_state_.resize(graph_.num_edges(), 0);
    blocked_.resize(graph_.num_edges(), 0);
  }
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const int e = graph_.find_edge(path[i], path[i + 1]);
    if (edge_state_[e] == 0) {
      ++stats_.edge_checks;
      const std::vector<double>&a = graph_.node(path[i]).mean_goal,
            &b = graph_.node(path[i + 1]).mean_goal;
      bool stands = true;
      if (a.size() >= 2 && geometry_->free(a[0], a[1]) && geometry_->free(b[0], b[1]) &&
          !geometry_->motion_free(a[0], a[1], b[0], b[1])) {
        ++stats_.motion_plans;
        MotionSettings ms;
        ms.time_limit = settings_.motion_time_limit_ms / 1000.0;
        MotionPlan mp = plan_motion(*geometry_, {a[0], a[1]}, {b[0], b[1]}, ms);
        const double straight = std::hypot(b[0] - a[0], b[1] - a[1]);
        stands = mp && mp.length <= settings_.geodesic_slack * straight + 1e-9;
      }
      edge_state_[e] = stands ? 1 : 2;
      if (!stands) ++stats_.edges_blocked;
    }
    if (edge_state_[e] == 2) return static_cast<int>(i);
  }
  return -1;
}

PlannerDecision GraphPlanner::step(const CodeTuple& current, const double* achieved) {
  PlannerDecision d = decide(current, achieved);
  // the waypoint the agent is chasing, for a recovery's subgoal (random steps keep it)
  if (!d.random) last_node_ = d.use_goal ? -1 : d.node;
  return d;
}

PlannerDecision GraphPlanner::decide(const CodeTuple& current, const double* achieved) {
  PlannerDecision d;
  if (goal_node_ < 0) return d;  // graph too small: chase the goal
  int cur = graph_.find(current);
  if (cur < 0) cur = graph_.nearest_node(achieved);
  // Arrival at the edge: its code, or within frontier_radius of its prototype (an edge node is a
  // rare code, often a small cell the ant passes beside).
  if (random_left_ == 0 && random_pending() && (exploring_ || goal_beyond_) &&
      (cur == goal_node_ ||
       within(graph_.node(goal_node_).mean_goal, achieved, settings_.frontier_radius))) {
    random_done_ = true;
    random_left_ = settings_.explore_random_steps;
    recover_left_ = 0;  // the phase replaces a recovery under way; the path is planned afresh
    recovered_ = false;
    ++stats_.random_phases;
  }
  if (random_left_ > 0) {
    if (--random_left_ == 0) {
      // the phase is over: the next leg is a fresh plan from wherever the random steps left the
      // agent (no stall is charged to the edge it came by), and a frontier_stay episode hops on
      path_.clear();
      planned_this_episode_ = false;
      progress_ = since_progress_ = 0;
      hop_after_random_ = true;
    }
    ++stats_.random_steps;
    d.random = true;
    d.use_goal = false;  // the step's subgoal is the edge node (replay.goal_source=subgoal)
    d.node = goal_node_;
    return d;
  }
  if (recover_left_ > 0) {
    --recover_left_;
    ++stats_.recover_steps;
    d.random = true;
    d.use_goal = recover_node_ < 0;
    d.node = recover_node_;
    return d;
  }
  const bool hop = cur == goal_node_ || hop_after_random_;
  hop_after_random_ = false;
  if (hop && exploring_ && settings_.frontier_stay && explore_) {
    // stay at the edge: the next frontier node near this one, so the rest of the episode's
    // exploration noise is spent where it can reach new ground
    const int next =
        draw_frontier_node(graph_, settings_.frontier_radius, *explore_,
                           graph_.node(cur).mean_goal.data(), settings_.frontier_reach, cur);
    if (next >= 0) {
      goal_node_ = next;
      ++stats_.frontier_hops;
      path_.clear();
      planned_this_episode_ = false;  // plan to it now (a new target, not a replan)
    }
  }
  if (cur == goal_node_) {
    goal_node_reached_ = true;
    return d;
  }

  // Where is the agent on the current path? Only forward positions count as progress.
  int pos = -1;
  for (int i = static_cast<int>(path_.size()) - 1; i >= progress_ && i >= 0; --i)
    if (path_[i] == cur) {
      pos = i;
      break;
    }
  // ... or near a later path node's prototype (reach_radius): a code the agent passes beside
  // counts as passed
  // (the first such node ahead: a later one within reach may lie across a thin wall)
  if (settings_.reach_radius > 0 && pos <= progress_)
    for (int i = progress_ + 1; i < static_cast<int>(path_.size()); ++i)
      if (within(graph_.node(path_[i]).mean_goal, achieved, settings_.reach_radius)) {
        pos = i;
        break;
      }
  if (pos > progress_) {
    progress_ = pos;
    since_progress_ = 0;
    recovered_ = false;  // a later stall gets its own recovery
  } else {
    ++since_progress_;
  }
  // Between two path nodes the agent may pass through codes that are not on the path; it keeps
  // chasing the same target then, and only a lack of progress triggers a replan.
  // After a failed search the agent chases the goal for stuck_steps before the next try.
  const bool due = !planned_this_episode_ || since_progress_ > settings_.stuck_steps;
  if (path_.empty() && !due) return d;
  // a stall along a path (without one the agent chases the goal and retries the search)
  const bool stalled =
      planned_this_episode_ && !path_.empty() && since_progress_ > settings_.stuck_steps;
  if (stalled && settings_.recover_steps > 0 && !recovered_) {
    // random steps first; if they carry the agent onto a later path node it goes on, otherwise
    // the next step is due again and replans
    recovered_ = true;
    recover_left_ = settings_.recover_steps - 1;
    ++stats_.recoveries;
    ++stats_.recover_steps;
    recover_node_ = last_node_;
    d.random = true;
    d.use_goal = recover_node_ < 0;
    d.node = recover_node_;
    return d;
  }
  if (due) {
    recovered_ = false;
    if (settings_.prune_after > 0 && planned_this_episode_ &&
        progress_ + 1 < static_cast<int>(path_.size())) {
      // the agent stalled on the edge out of the last path node it reached
      const int e = graph_.find_edge(path_[progress_], path_[progress_ + 1]);
      if (e >= 0) {
        failures_.resize(graph_.num_edges(), 0);
        blocked_.resize(graph_.num_edges(), 0);
        if (++failures_[e] == settings_.prune_after) {
          blocked_[e] = 1;
          ++stats_.edges_pruned;
        }
      }
    }
    plan(cur);
    d.replanned = true;
    d.status = last_status_;
    if (path_.empty()) return d;  // no path: chase the goal
  } else {
    d.status = SearchStatus::kFound;
  }
  // farthest node within the horizon, at least one step ahead
  int k = progress_ + 1;
  while (k + 1 < static_cast<int>(path_.size()) &&
         prefix_cost_[k + 1] - prefix_cost_[progress_] <= settings_.horizon)
    ++k;
  // ... that the agent can see: a node around a corner gives way to an earlier one
  if (geometry_ && settings_.line_of_sight && graph_.goal_dim() >= 2) {
    while (k > progress_ + 1) {
      const std::vector<double>& p = graph_.node(path_[k]).mean_goal;
      if (geometry_->motion_free(achieved[0], achieved[1], p[0], p[1])) break;
      --k;
      ++stats_.sight_checks_failed;
    }
  }
  if (k >= static_cast<int>(path_.size()) - 1) {
    // The goal node is within reach: chase the goal itself, except when the node is the target
    // (a frontier_stay episode, whose goal lies elsewhere; an episode at the edge of the graph
    // still owed its random phase, which starts on arrival at the node, not near the goal).
    const bool edge_target = (exploring_ || goal_beyond_) && random_pending();
    if (settings_.reach_goal_node && goal_beyond_ &&
        within(graph_.node(goal_node_).mean_goal, achieved, settings_.frontier_radius))
      goal_node_reached_ = true;  // from here on the goal, even if the agent drifts back out
    const bool short_of_edge = settings_.reach_goal_node && goal_beyond_ && !goal_node_reached_;
    if (!(exploring_ && settings_.frontier_stay) && !edge_target && !short_of_edge) return d;
    k = static_cast<int>(path_.size()) - 1;
  }
  d.use_goal = false;
  d.node = path_[k];
  return d;
}

int bridge_components(GoalGraph& graph, const Geometry& geometry, double max_distance, int steps) {
  const int n = graph.num_nodes();
  if (n < 2 || graph.goal_dim() < 2 || !(max_distance > 0)) return 0;
  std::vector<int> parent(n);
  for (int i = 0; i < n; ++i) parent[i] = i;
  auto root = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int e = 0; e < graph.num_edges(); ++e)
    if (graph.usable(e)) parent[root(graph.edge(e).from)] = root(graph.edge(e).to);
  struct Pair {
    double d;
    int a, b;
  };
  std::vector<Pair> pairs;
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      if (root(a) == root(b)) continue;
      const auto &pa = graph.node(a).mean_goal, &pb = graph.node(b).mean_goal;
      const double d = std::hypot(pa[0] - pb[0], pa[1] - pb[1]);
      if (d <= max_distance) pairs.push_back({d, a, b});
    }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) {
    return x.d < y.d || (x.d == y.d && (x.a < y.a || (x.a == y.a && x.b < y.b)));
  });
  int added = 0;
  for (const Pair& p : pairs) {
    if (root(p.a) == root(p.b)) continue;
    const auto &pa = graph.node(p.a).mean_goal, &pb = graph.node(p.b).mean_goal;
    if (!geometry.motion_free(pa[0], pa[1], pb[0], pb[1])) continue;
    graph.add_edge_observation(graph.node(p.a).code, graph.node(p.b).code, steps);
    graph.add_edge_observation(graph.node(p.b).code, graph.node(p.a).code, steps);
    parent[root(p.a)] = root(p.b);
    added += 2;
  }
  return added;
}

}  // namespace dgrl
