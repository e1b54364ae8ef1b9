#pragma once
// GraphPlanner: turns shortest paths in the goal graph into a stream of subgoal codes.
//
// At an episode's start the goal is mapped to its node (its code's node, or the node whose
// prototype is nearest when the goal's code was never seen). At each step the caller passes the
// code of the agent's achieved goal; the planner
//   - plans from the agent's node to the goal node when it has no path, or after `stuck_steps`
//     steps without progress along it (a replan from wherever the agent is then);
//   - advances along the path as soon as the agent's code is a later node of it;
//   - hands out the farthest path node whose path cost from the agent's node is <= horizon (at
//     least the next node), so the low level chases waypoints a few steps ahead;
//   - hands out the goal itself once the agent is at the goal node, or when no path exists.
#include <string>
#include <vector>

#include "core/code_tuple.h"
#include "graph/goal_graph.h"
#include "graph/search.h"

namespace dgrl {

struct PlannerSettings {
  std::string search = "astar";  // astar | dijkstra
  double horizon = 10;           // path cost (steps) the handed-out node may lie ahead
  int stuck_steps = 30;          // steps without progress along the path before replanning
  int min_nodes = 10;            // below this many graph nodes the planner hands out the goal
  long long max_expansions = 0;  // node expansions per search (0: no limit)
  double time_limit_ms = 50;     // wall time per search (0: no limit); far above what graphs of
                                 // replay size need (< 1 ms), so it only guards huge graphs
};

struct PlannerDecision {
  bool use_goal = true;  // true: chase the episode goal itself; false: chase `node`
  int node = -1;         // target node index when !use_goal
  SearchStatus status = SearchStatus::kUnreachable;  // status of the latest search
  bool replanned = false;                            // a search ran at this step
};

struct PlannerStats {
  long long searches = 0;     // searches run (first plan + replans)
  long long replans = 0;      // searches after the first in an episode
  long long failures = 0;     // searches that found no path
  long long limited = 0;      // of those, searches stopped by max_expansions / time_limit_ms
  double search_seconds = 0;  // total wall time in search
  long long expanded = 0;     // nodes expanded in total
};

class GraphPlanner {
 public:
  GraphPlanner(const GoalGraph& graph, PlannerSettings settings);

  // New episode towards `goal` (goal_dim values) whose code is goal_code.
  void reset(const CodeTuple& goal_code, const double* goal);
  // One decision for the agent's current code and achieved goal.
  PlannerDecision step(const CodeTuple& current, const double* achieved);

  const std::vector<int>& path() const { return path_; }
  int goal_node() const { return goal_node_; }
  const PlannerStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }

 private:
  const GoalGraph& graph_;
  PlannerSettings settings_;
  int goal_node_ = -1;
  std::vector<int> path_;
  std::vector<double> prefix_cost_;  // cumulative path cost up to each path index
  int progress_ = 0;                 // furthest path index the agent has reached
  int since_progress_ = 0;
  bool planned_this_episode_ = false;
  SearchStatus last_status_ = SearchStatus::kUnreachable;
  PlannerStats stats_;

  void plan(int from);
};

}  // namespace dgrl
