#include "graph/goal_graph.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>

#include "core/error.h"
#include "graph/goal_graph_detail.h"

namespace dgrl {
namespace {

using graph_detail::edge_key;
using graph_detail::printable;

double distance(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// Revisions are drawn from one process-wide counter, so two graphs never share one by accident
// (a graph loaded into the object a planner points to gets a new one).
std::atomic<unsigned long long> g_revisions{0};

}  // namespace

void GoalGraph::touch() { revision_ = ++g_revisions; }

GoalGraph::GoalGraph(int goal_dim, GraphSettings settings)
    : goal_dim_(goal_dim), settings_(std::move(settings)) {
  touch();
  if (goal_dim_ < 1) {
    throw Error("graph: goal_dim: " + std::to_string(goal_dim_) + " (expected an integer >= 1)");
  }
  if (settings_.window < 1) {
    throw Error("graph.window: " + std::to_string(settings_.window) +
                " (expected an integer >= 1)");
  }
  if (settings_.min_edge_count < 0) {
    throw Error("graph.min_edge_count: " + std::to_string(settings_.min_edge_count) +
                " (expected an integer >= 0)");
  }
}

void GoalGraph::clear() {
  touch();
  nodes_.clear();
  edges_.clear();
  out_.clear();
  index_.clear();
  edge_index_.clear();
}

void GoalGraph::check_code(const CodeTuple& code, const char* where) const {
  if (code.empty()) throw Error(std::string(where) + ": empty code tuple (expected >= 1 entry)");
  for (int32_t v : code) {
    if (v < 0) {
      throw Error(std::string(where) + ": code " + dgrl::to_string(code) +
                  " has a negative entry (expected entries >= 0)");
    }
  }
  // All codes come from one quantizer, so they share a length; a mismatch means mixed data.
  if (!nodes_.empty() && code.size() != nodes_[0].code.size()) {
    throw Error(std::string(where) + ": code " + dgrl::to_string(code) + " has " +
                std::to_string(code.size()) + " entries (expected " +
                std::to_string(nodes_[0].code.size()) + " like the graph's other codes)");
  }
}

void GoalGraph::check_edge_index(int e, const char* where) const {
  if (e < 0 || e >= num_edges()) {
    throw Error(std::string(where) + ": edge index " + std::to_string(e) + " (expected [0, " +
                std::to_string(num_edges()) + "))");
  }
}

int GoalGraph::intern(const CodeTuple& code) {
  auto it = index_.find(code);
  if (it != index_.end()) return it->second;
  int id = num_nodes();
  GraphNode n;
  n.code = code;
  n.mean_goal.assign(goal_dim_, 0.0);
  nodes_.push_back(std::move(n));
  out_.emplace_back();
  index_.emplace(code, id);
  return id;
}

void GoalGraph::visit(int node, const double* goal) {
  GraphNode& n = nodes_[node];
  ++n.visits;
  // Running mean: exact for the first visit, no sum that could grow without bound.
  double inv = 1.0 / static_cast<double>(n.visits);
  for (int d = 0; d < goal_dim_; ++d) n.mean_goal[d] += (goal[d] - n.mean_goal[d]) * inv;
}

double GoalGraph::base_cost(const GraphEdge& e) const {
  if (settings_.edge_cost == EdgeCost::kMinSteps) return e.min_steps;
  if (settings_.edge_cost == EdgeCost::kUnit) return 1.0;
  return e.mean_steps;
}

void GoalGraph::observe_edge(int from, int to, int steps) {
  long long key = edge_key(from, to);
  auto it = edge_index_.find(key);
  int e;
  if (it == edge_index_.end()) {
    e = num_edges();
    GraphEdge edge;
    edge.from = from;
    edge.to = to;
    edges_.push_back(edge);
    out_[from].push_back(e);
    edge_index_.emplace(key, e);
  } else {
    e = it->second;
  }
  GraphEdge& edge = edges_[e];
  ++edge.count;
  if (edge.count == 1) {
    edge.min_steps = steps;
    edge.mean_steps = steps;
  } else {
    edge.min_steps = std::min(edge.min_steps, steps);
    edge.mean_steps += (steps - edge.mean_steps) / static_cast<double>(edge.count);
  }
  if (!edge.cost_overridden) edge.cost = base_cost(edge);
}

void GoalGraph::observe_episode(const std::vector<CodeTuple>& codes, const double* achieved) {
  if (codes.empty()) return;
  const char* where = "GoalGraph::observe_episode";
  if (achieved == nullptr) throw Error(std::string(where) + ": achieved goals are missing");
  // Validate everything first so a bad episode leaves the graph untouched.
  for (const CodeTuple& c : codes) {
    check_code(c, where);
    if (nodes_.empty() && c.size() != codes[0].size()) {
      throw Error(std::string(where) + ": codes of " + std::to_string(codes[0].size()) + " and " +
                  std::to_string(c.size()) + " entries in one episode (expected one length)");
    }
  }
  const size_t steps = codes.size();
  for (size_t i = 0; i < steps * static_cast<size_t>(goal_dim_); ++i) {
    if (!std::isfinite(achieved[i])) {
      throw Error(std::string(where) + ": achieved goal at step " + std::to_string(i / goal_dim_) +
                  " is not finite (expected finite values)");
    }
  }

  touch();
  std::vector<int> ids(steps);
  for (size_t t = 0; t < steps; ++t) {
    ids[t] = intern(codes[t]);
    visit(ids[t], achieved + t * goal_dim_);
  }
  // seen[b] == t marks b as already reached in the window after step t, so only the first
  // occurrence makes an observation and the scan is O(T * window) whatever the window.
  std::vector<long long> seen(nodes_.size(), -1);
  const long long last = static_cast<long long>(steps) - 1;
  for (long long t = 0; t < last; ++t) {
    const int a = ids[t];
    const long long reach = std::min<long long>(settings_.window, last - t);
    for (long long j = 1; j <= reach; ++j) {
      const int b = ids[t + j];
      if (b == a || seen[b] == t) continue;
      seen[b] = t;
      observe_edge(a, b, static_cast<int>(j));
    }
  }
}

int GoalGraph::add_node(const CodeTuple& code, const double* goal) {
  const char* where = "GoalGraph::add_node";
  check_code(code, where);
  if (goal == nullptr) throw Error(std::string(where) + ": goal is missing");
  for (int d = 0; d < goal_dim_; ++d) {
    if (!std::isfinite(goal[d])) {
      throw Error(std::string(where) + ": goal is not finite (expected finite values)");
    }
  }
  touch();
  int id = intern(code);
  visit(id, goal);
  return id;
}

void GoalGraph::add_edge_observation(const CodeTuple& from, const CodeTuple& to, int steps) {
  const char* where = "GoalGraph::add_edge_observation";
  int a = find(from), b = find(to);
  if (a < 0)
    throw Error(std::string(where) + ": unknown code " + dgrl::to_string(from) +
                " (expected a node added before)");
  if (b < 0)
    throw Error(std::string(where) + ": unknown code " + dgrl::to_string(to) +
                " (expected a node added before)");
  if (a == b)
    throw Error(std::string(where) + ": self-transition " + dgrl::to_string(from) +
                " (expected two different codes)");
  if (steps < 1)
    throw Error(std::string(where) + ": steps " + std::to_string(steps) +
                " (expected an integer >= 1)");
  touch();
  observe_edge(a, b, steps);
}

int GoalGraph::find(const CodeTuple& code) const {
  auto it = index_.find(code);
  return it == index_.end() ? -1 : it->second;
}

int GoalGraph::find_edge(int from, int to) const {
  if (from < 0 || from >= num_nodes() || to < 0 || to >= num_nodes()) return -1;
  auto it = edge_index_.find(edge_key(from, to));
  return it == edge_index_.end() ? -1 : it->second;
}

int GoalGraph::nearest_node(const double* goal) const {
  if (nodes_.empty() || goal == nullptr) return -1;
  int best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < num_nodes(); ++i) {
    double d = 0;
    for (int k = 0; k < goal_dim_; ++k) {
      double diff = nodes_[i].mean_goal[k] - goal[k];
      d += diff * diff;
    }
    if (best < 0 || d < best_d) {
      best = i;
      best_d = d;
    }
  }
  return best;
}

bool GoalGraph::usable(int e) const {
  if (e < 0 || e >= num_edges()) return false;
  const GraphEdge& edge = edges_[e];
  return !edge.pruned && edge.count >= settings_.min_edge_count;
}

void GoalGraph::set_edge_cost(int e, double cost) {
  check_edge_index(e, "GoalGraph::set_edge_cost");
  if (!std::isfinite(cost) || cost < 0) {
    throw Error("GoalGraph::set_edge_cost: cost " + std::to_string(cost) +
                " (expected a finite value >= 0; clamp learned distances before setting them)");
  }
  touch();
  edges_[e].cost = cost;
  edges_[e].cost_overridden = true;
}

void GoalGraph::prune_edge(int e) {
  check_edge_index(e, "GoalGraph::prune_edge");
  touch();
  edges_[e].pruned = true;
}

double GoalGraph::heuristic_scale() const {
  double best = std::numeric_limits<double>::infinity();
  for (int e = 0; e < num_edges(); ++e) {
    if (!usable(e)) continue;
    double d = distance(nodes_[edges_[e].from].mean_goal, nodes_[edges_[e].to].mean_goal);
    if (!(d > 0)) continue;
    best = std::min(best, edges_[e].cost / d);
  }
  if (!std::isfinite(best)) return 0;
  // A hair below the minimum so that rounding in s * d never makes the heuristic overestimate.
  return best * (1 - 1e-12);
}

int GoalGraph::connected_components() const {
  std::vector<int> parent(nodes_.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];  // path halving
    return x;
  };
  int components = num_nodes();
  for (int e = 0; e < num_edges(); ++e) {
    if (!usable(e)) continue;
    int a = root(edges_[e].from), b = root(edges_[e].to);
    if (a != b) {
      parent[a] = b;
      --components;
    }
  }
  return components;
}

}  // namespace dgrl
