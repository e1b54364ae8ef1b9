#pragma once
// Shortest paths on a GoalGraph over usable edges (see GoalGraph::usable), by edge cost.
#include <vector>

#include "graph/goal_graph.h"

namespace dgrl {

enum class SearchStatus { kFound, kUnreachable, kUnknownStart, kUnknownGoal, kLimitReached };
// "found", "unreachable", "unknown_start", "unknown_goal", "limit_reached"
const char* to_string(SearchStatus s);

struct PlanResult {
  SearchStatus status = SearchStatus::kUnreachable;
  std::vector<int> path;   // node indices from start to goal inclusive; empty unless kFound
  double cost = 0;         // sum of edge costs along path
  long long expanded = 0;  // nodes popped from the open list
  explicit operator bool() const { return status == SearchStatus::kFound; }
};

// Budget of one search; 0 means no limit. A search that hits either stops with kLimitReached and
// no path (a partial path is not a plan). The expansion budget is deterministic; the wall-clock
// one is a guard for huge graphs and is checked every 64 expansions.
struct SearchLimits {
  long long max_expansions = 0;
  double time_limit_s = 0;
  // Edges to ignore on top of the unusable ones (blocked[e] != 0), e.g. edges a geometry check
  // rejected; null or shorter than num_edges(): none beyond its size.
  const std::vector<char>* blocked = nullptr;
};

// from / to are node indices; an index outside [0, num_nodes) gives kUnknownStart / kUnknownGoal.
PlanResult dijkstra(const GoalGraph& g, int from, int to);
// A* with h(n) = heuristic_scale() * ||mean_goal(n) - mean_goal(to)||, which is admissible, so the
// cost equals Dijkstra's.
PlanResult astar(const GoalGraph& g, int from, int to);
// The same with a given heuristic scale, so many queries on one graph compute heuristic_scale()
// (O(E)) once. Any scale in [0, g.heuristic_scale()] keeps the result optimal; 0 is Dijkstra.
PlanResult astar(const GoalGraph& g, int from, int to, double heuristic_scale);
// Both searches under limits (heuristic_scale 0 is Dijkstra).
PlanResult search(const GoalGraph& g, int from, int to, double heuristic_scale,
                  const SearchLimits& limits);
// Costs to `to` from every node (reverse Dijkstra); +inf where unreachable. Empty if `to` is not
// a node index.
std::vector<double> costs_to(const GoalGraph& g, int to);

// The graph's usable edges as one contiguous adjacency (per node: target, cost and edge index of
// each out-edge, in out_edges order) and its node prototypes as one array, with the heuristic
// scale, for many searches on one unchanging graph. Searching it gives exactly what search() on
// the graph gives (same relaxation order, same arithmetic), faster: search() follows out_edges to
// scattered GraphEdge records and each node's own mean_goal vector, and on a large graph that
// memory traffic is most of its time. Building it is O(N + E), about one search's cost.
class SearchIndex {
 public:
  explicit SearchIndex(const GoalGraph& g);
  // whether the graph is unchanged since the index was built (GoalGraph::revision)
  bool current(const GoalGraph& g) const { return g.revision() == revision_; }
  // g.heuristic_scale() as of the build
  double heuristic_scale() const { return scale_; }
  int num_nodes() const { return static_cast<int>(offset_.size()) - 1; }
  PlanResult search(int from, int to, double heuristic_scale, const SearchLimits& limits) const;

 private:
  unsigned long long revision_;
  int goal_dim_;
  double scale_;
  std::vector<int> offset_;    // node u's edges are [offset_[u], offset_[u + 1])
  std::vector<int> target_;    // per adjacency entry: the edge's target node
  std::vector<int> edge_;      // per adjacency entry: the edge's index in the graph
  std::vector<double> cost_;   // per adjacency entry: the edge's cost
  std::vector<double> proto_;  // num_nodes x goal_dim prototypes (mean goals), row-major
  friend struct IndexAdjacency;
};

}  // namespace dgrl
