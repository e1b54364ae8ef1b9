#include "graph/search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <queue>
#include <vector>

namespace dgrl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct OpenEntry {
  double f;  // g + h
  double g;
  int node;
};

// Min-heap on f; among equal f the larger g first, which is the deeper node and so nearer the
// goal; this makes A* settle fewer nodes on ties.
struct OpenOrder {
  bool operator()(const OpenEntry& a, const OpenEntry& b) const {
    if (a.f != b.f) return a.f > b.f;
    return a.g < b.g;
  }
};

// Euclidean distance of two goal_dim-vectors, summed in index order: the graph adjacency and the
// index adjacency must give bit-identical heuristics.
double euclid(const double* a, const double* b, size_t dim) {
  double s = 0;
  for (size_t i = 0; i < dim; ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

// The graph itself as best_first's adjacency.
struct GraphAdjacency {
  const GoalGraph& g;
  int num_nodes() const { return g.num_nodes(); }
  double distance(int a, int b) const {
    return euclid(g.node(a).mean_goal.data(), g.node(b).mean_goal.data(),
                  g.node(a).mean_goal.size());
  }
  // f(edge index, target, cost) for each usable out-edge of u, in out_edges order
  template <class F>
  void for_each_out(int u, F&& f) const {
    for (int e : g.out_edges(u)) {
      if (!g.usable(e)) continue;
      const GraphEdge& edge = g.edge(e);
      f(e, edge.to, edge.cost);
    }
  }
};

}  // namespace

// A SearchIndex as best_first's adjacency (a friend of SearchIndex, outside the anonymous
// namespace for that reason).
struct IndexAdjacency {
  const SearchIndex& x;
  int num_nodes() const { return x.num_nodes(); }
  double distance(int a, int b) const {
    const size_t d = static_cast<size_t>(x.goal_dim_);
    return euclid(x.proto_.data() + a * d, x.proto_.data() + b * d, d);
  }
  template <class F>
  void for_each_out(int u, F&& f) const {
    for (int k = x.offset_[u]; k < x.offset_[u + 1]; ++k) f(x.edge_[k], x.target_[k], x.cost_[k]);
  }
};

namespace {

// A* over usable edges; scale 0 is plain Dijkstra. Binary heap with lazy deletion: a node may
// sit in the heap several times and only its first pop (the settled one) is expanded. With a
// consistent heuristic that first pop carries the optimal g.
template <class Adjacency>
PlanResult best_first(const Adjacency& adj, int from, int to, double scale,
                      const SearchLimits& limits = {}) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  const int n = adj.num_nodes();
  if (from < 0 || from >= n) {
    r.status = SearchStatus::kUnknownStart;
    return r;
  }
  if (to < 0 || to >= n) {
    r.status = SearchStatus::kUnknownGoal;
    return r;
  }
  // NaN or negative scales would break admissibility; treat them as "no heuristic".
  if (!(scale > 0) || !std::isfinite(scale)) scale = 0;
  auto h = [&](int v) { return scale > 0 ? scale * adj.distance(v, to) : 0.0; };
  const std::vector<char>* blocked = limits.blocked;
  const int n_blocked = blocked ? static_cast<int>(blocked->size()) : 0;

  std::vector<double> dist(n, kInf);
  std::vector<int> parent(n, -1);
  std::vector<char> closed(n, 0);
  std::priority_queue<OpenEntry, std::vector<OpenEntry>, OpenOrder> open;
  dist[from] = 0;
  open.push({h(from), 0.0, from});
  while (!open.empty()) {
    OpenEntry top = open.top();
    open.pop();
    const int u = top.node;
    if (closed[u]) continue;  // stale duplicate
    closed[u] = 1;
    ++r.expanded;
    if (u == to) break;
    if (limits.max_expansions > 0 && r.expanded >= limits.max_expansions) {
      r.status = SearchStatus::kLimitReached;
      return r;
    }
    if (limits.time_limit_s > 0 && r.expanded % 64 == 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >
            limits.time_limit_s) {
      r.status = SearchStatus::kLimitReached;
      return r;
    }
    adj.for_each_out(u, [&](int e, int v, double cost) {
      if (e < n_blocked && (*blocked)[e]) return;
      if (closed[v]) return;
      const double nd = dist[u] + cost;
      if (nd < dist[v]) {
        dist[v] = nd;
        parent[v] = u;
        open.push({nd + h(v), nd, v});
      }
    });
  }
  if (!closed[to]) {
    r.status = SearchStatus::kUnreachable;
    return r;
  }
  r.status = SearchStatus::kFound;
  r.cost = dist[to];
  for (int v = to; v != -1; v = parent[v]) r.path.push_back(v);
  std::reverse(r.path.begin(), r.path.end());
  return r;
}

}  // namespace

const char* to_string(SearchStatus s) {
  switch (s) {
    case SearchStatus::kFound:
      return "found";
    case SearchStatus::kUnreachable:
      return "unreachable";
    case SearchStatus::kUnknownStart:
      return "unknown_start";
    case SearchStatus::kUnknownGoal:
      return "unknown_goal";
    case SearchStatus::kLimitReached:
      return "limit_reached";
  }
  return "unknown";
}

PlanResult dijkstra(const GoalGraph& g, int from, int to) {
  return best_first(GraphAdjacency{g}, from, to, 0);
}

PlanResult astar(const GoalGraph& g, int from, int to) {
  // Skip the O(E) scale computation when the query is rejected anyway.
  if (from < 0 || from >= g.num_nodes() || to < 0 || to >= g.num_nodes()) {
    return best_first(GraphAdjacency{g}, from, to, 0);
  }
  return best_first(GraphAdjacency{g}, from, to, g.heuristic_scale());
}

PlanResult astar(const GoalGraph& g, int from, int to, double heuristic_scale) {
  return best_first(GraphAdjacency{g}, from, to, heuristic_scale);
}

PlanResult search(const GoalGraph& g, int from, int to, double heuristic_scale,
                  const SearchLimits& limits) {
  return best_first(GraphAdjacency{g}, from, to, heuristic_scale, limits);
}

SearchIndex::SearchIndex(const GoalGraph& g)
    : revision_(g.revision()), goal_dim_(g.goal_dim()), scale_(g.heuristic_scale()) {
  const int n = g.num_nodes();
  offset_.assign(n + 1, 0);
  for (int u = 0; u < n; ++u) {
    int usable = 0;
    for (int e : g.out_edges(u)) usable += g.usable(e);
    offset_[u + 1] = offset_[u] + usable;
  }
  target_.resize(offset_[n]);
  edge_.resize(offset_[n]);
  cost_.resize(offset_[n]);
  for (int u = 0, k = 0; u < n; ++u) {
    for (int e : g.out_edges(u)) {
      if (!g.usable(e)) continue;
      target_[k] = g.edge(e).to;
      edge_[k] = e;
      cost_[k] = g.edge(e).cost;
      ++k;
    }
  }
  proto_.resize(static_cast<size_t>(n) * goal_dim_);
  for (int u = 0; u < n; ++u)
    std::copy(g.node(u).mean_goal.begin(), g.node(u).mean_goal.end(),
              proto_.begin() + static_cast<size_t>(u) * goal_dim_);
}

PlanResult SearchIndex::search(int from, int to, double heuristic_scale,
                               const SearchLimits& limits) const {
  return best_first(IndexAdjacency{*this}, from, to, heuristic_scale, limits);
}

std::vector<double> costs_to(const GoalGraph& g, int to) {
  const int n = g.num_nodes();
  if (to < 0 || to >= n) return {};
  // Reverse adjacency over usable edges, built per call: the graph stores only out-edges.
  std::vector<std::vector<int>> in(n);
  for (int e = 0; e < g.num_edges(); ++e) {
    if (g.usable(e)) in[g.edge(e).to].push_back(e);
  }
  std::vector<double> dist(n, kInf);
  std::vector<char> closed(n, 0);
  std::priority_queue<OpenEntry, std::vector<OpenEntry>, OpenOrder> open;
  dist[to] = 0;
  open.push({0.0, 0.0, to});
  while (!open.empty()) {
    const int u = open.top().node;
    open.pop();
    if (closed[u]) continue;
    closed[u] = 1;
    for (int e : in[u]) {
      const GraphEdge& edge = g.edge(e);
      const int v = edge.from;
      const double nd = dist[u] + edge.cost;
      if (nd < dist[v]) {
        dist[v] = nd;
        open.push({nd, nd, v});
      }
    }
  }
  return dist;
}

}  // namespace dgrl
