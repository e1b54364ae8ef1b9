#pragma once
// Shortest paths on a GoalGraph over usable edges (see GoalGraph::usable), by edge cost.
#include <vector>

#include "graph/goal_graph.h"

namespace dgrl {

enum class SearchStatus { kFound, kUnreachable, kUnknownStart, kUnknownGoal };
// "found", "unreachable", "unknown_start", "unknown_goal"
const char* to_string(SearchStatus s);

struct PlanResult {
  SearchStatus status = SearchStatus::kUnreachable;
  std::vector<int> path;   // node indices from start to goal inclusive; empty unless kFound
  double cost = 0;         // sum of edge costs along path
  long long expanded = 0;  // nodes popped from the open list
  explicit operator bool() const { return status == SearchStatus::kFound; }
};

// from / to are node indices; an index outside [0, num_nodes) gives kUnknownStart / kUnknownGoal.
PlanResult dijkstra(const GoalGraph& g, int from, int to);
// A* with h(n) = heuristic_scale() * ||mean_goal(n) - mean_goal(to)||, which is admissible, so the
// cost equals Dijkstra's.
PlanResult astar(const GoalGraph& g, int from, int to);
// The same with a given heuristic scale, so many queries on one graph compute heuristic_scale()
// (O(E)) once. Any scale in [0, g.heuristic_scale()] keeps the result optimal; 0 is Dijkstra.
PlanResult astar(const GoalGraph& g, int from, int to, double heuristic_scale);
// Costs to `to` from every node (reverse Dijkstra); +inf where unreachable. Empty if `to` is not
// a node index.
std::vector<double> costs_to(const GoalGraph& g, int to);

}  // namespace dgrl
