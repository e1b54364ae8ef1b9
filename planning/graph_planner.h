#pragma once
// GraphPlanner: turns shortest paths in the goal graph into a stream of subgoal codes.
//
// At an episode's start the goal is mapped to its node (its code's node, or the node whose
// prototype is nearest when the goal's code was never seen). At each step the caller passes the
// code of the agent's achieved goal; the planner
//   - plans from the agent's node to the goal node when it has no path, or after `stuck_steps`
//     steps without progress along it (a replan from wherever the agent is then);
//   - advances along the path as soon as the agent's code is a later node of it (or, with
//     reach_radius, its achieved goal lies that near a later node's prototype);
//   - hands out the farthest path node whose path cost from the agent's node is <= horizon (at
//     least the next node), so the low level chases waypoints a few steps ahead;
//   - hands out the goal itself once the goal node is within the horizon, or the agent is at
//     it, or no path exists (except on the last leg to an edge node, below, and with
//     reach_goal_node for a goal beyond the graph).
// With a Geometry (set_geometry), every edge of a found path is checked between its nodes'
// prototypes: it stands if the disc sweep along the segment is free, or if OMPL finds an exact
// motion no longer than geodesic_slack times the segment (a corner the straight line clips);
// otherwise the edge is blocked for the episode and the search runs again. Prototypes inside an
// obstacle (a code straddling a wall) cannot be judged and their edges stand.
// With prune_after > 0, a replan caused by a lack of progress counts a failure against the edge
// the agent was on (path node it reached -> next node); at prune_after failures the edge is
// pruned (SGM) and stays out of every later search of this planner.
// With explore_frontier > 0 and an exploration stream (training only), that share of episodes
// targets a frontier node instead of the goal's node: drawn with probability proportional to
// 1 / (visits of all nodes within frontier_radius of its prototype), so the edge of what replay
// has reached is chosen far more often than the well-trodden middle. On reaching it the low
// level chases the episode's own goal from there, or, with frontier_stay, the planner draws the
// next frontier node near it. A goal beyond the frontier otherwise maps to the nearest known
// node, which in a maze is often on the wrong side of a wall: the agent then spends the episode
// pushing against it.
// With explore_random_steps > 0 (training only), an episode whose target is the edge of the
// graph (its frontier node, or the goal's node when the goal lies more than frontier_radius from
// that node's prototype) chases that node itself on its last leg, and on arrival (its code, or
// within frontier_radius of its prototype) acts at random for that many steps, once (Go-Explore's
// explore-after-return): the low level conditioned on an edge code only goes back to that code's
// centre, so new ground comes from the random steps alone. Then it plans afresh from where it
// is: to the episode's goal, or, with frontier_stay, to the next frontier node.
#include <optional>
#include <string>
#include <vector>

#include "core/code_tuple.h"
#include "core/rng.h"
#include "graph/goal_graph.h"
#include "graph/search.h"
#include "planning/geometry.h"

namespace dgrl {

struct PlannerSettings {
  std::string search = "astar";  // astar | dijkstra
  double horizon = 10;           // path cost (steps) the handed-out node may lie ahead
  int stuck_steps = 30;          // steps without progress along the path before replanning
  int min_nodes = 10;            // below this many graph nodes the planner hands out the goal
  long long max_expansions = 0;  // node expansions per search (0: no limit)
  double time_limit_ms = 50;     // wall time per search (0: no limit); far above what graphs of
                                 // replay size need (< 1 ms), so it only guards huge graphs
  // Geometry check of planned edges: none | map (FCL on the task's MazeSpec walls; privileged:
  // the agent is told where the walls are) | octomap (FCL on an OctoMap of the goals replay
  // visited; nothing privileged). maze and occupancy are accepted as their older names. Built by
  // the trainer.
  std::string geometry = "none";
  double geometry_radius = 0.1;       // disc radius of the check (world units)
  double occupancy_resolution = 0.5;  // OctoMap voxel size for geometry=octomap
  double geodesic_slack = 1.5;        // OMPL motion may be this many times the segment's length
                                      // (a clipped corner is ~1.0-1.2; going around a wall more)
  double motion_time_limit_ms = 20;   // OMPL time per edge whose straight segment is blocked
  int max_geometry_replans = 8;       // searches per plan() with blocked edges before giving up
  // With a geometry: the handed-out waypoint is the farthest path node within the horizon that
  // the agent sees, i.e. whose straight sweep from the agent's achieved goal is free (at least
  // the next node). Without it the low level chases a node around a corner in a straight line
  // and pins the agent against the wall's edge (AntMaze's inner corner). false: horizon only.
  bool line_of_sight = true;
  // SGM-style pruning: an edge the agent failed to traverse (no progress past its source for
  // stuck_steps) this many times is pruned for the planner's lifetime, i.e. until the graph is
  // rebuilt (training) or for the whole evaluation; the planner then replans. 0: never prune.
  int prune_after = 0;
  // Geometry proposing connections: after each graph rebuild, weakly connected components whose
  // closest node prototypes are at most this far apart (world units) and joined by a free
  // straight sweep get edges both ways (bridge_components). 0: off; needs a geometry.
  double bridge_distance = 0;
  // Training only: probability that an episode explores the frontier (see above). 0: off.
  double explore_frontier = 0;
  // World units: the neighbourhood whose visits make a node's density (explore_frontier); with
  // explore_random_steps and reach_goal_node also how far a goal may lie from its node before it
  // counts as beyond the graph, and how near that node counts as arriving.
  double frontier_radius = 2;
  // A frontier episode that reaches its node draws the next one among the nodes within
  // frontier_reach of it (same weights) and goes on, for the rest of the episode, instead of
  // chasing the episode's goal (which a goal beyond the graph turns into a trip back).
  bool frontier_stay = false;
  double frontier_reach = 4;  // world units
  // Training only: steps of random actions, once per episode, on arriving (its code, or within
  // frontier_radius of its prototype) at the node the episode targets when that node is the edge
  // of the graph: a frontier episode's node, or the goal's node when the goal lies more than
  // frontier_radius from its prototype. On AntMaze the
  // ant's random actions carry it 1-2 units in 100-200 steps (warm-up episodes), about one code
  // cell past the edge. 0: off.
  int explore_random_steps = 0;
  // A goal beyond the graph (more than frontier_radius from the prototype of the node it maps
  // to) is chased only once the agent has been at that node (its code, or within
  // frontier_radius of its prototype); until then the node itself is the last waypoint.
  // false: the goal is handed out as soon as its node is within the horizon.
  // Why: a goal beyond the graph has a code the low level never reached, and conditioned on it
  // the ant stops short of the graph's own edge (AntMaze graph_s1 at 1M: most episodes end at
  // x = 8-9 of the top arm, its last node at x = 5.5). Evaluation and training alike.
  bool reach_goal_node = false;
  // Recovery (a navigation stack's recovery behaviour, e.g. ROS move_base's): on a stall
  // (stuck_steps without progress along a path; not while chasing the goal after a failed
  // search) the agent first acts at random for this many steps, once per stall, with the
  // waypoint it was chasing as the steps' subgoal, and the replan follows only if it is still
  // stuck then. Training and
  // evaluation (the caller draws the actions from its own seeded stream). Why: at AntMaze's inner
  // corner the ant pins itself on the wall's edge and stays there for the rest of the episode
  // under every waypoint the planner hands out (graph_s0 at 1M: 17/50 final episodes); a replan
  // from the same spot gives the same waypoints. 0: off.
  int recover_steps = 0;
  // World units: the agent also counts as having reached a path node when its achieved goal is
  // within this distance of the node's prototype (the first such node ahead), not only when its
  // code is the node's (arriving at the goal node itself still takes its code). Why: path nodes are
  // small code cells; at AntMaze's inner corner the ant stands ~0.7 from its waypoint's prototype
  // in a neighbouring cell and never enters it, so the planner never hands out the next waypoint.
  // With many code groups the cells are about one step of the ant (G = 8: ~0.1 m), and the ant
  // steps over its waypoint's cell: 0.5 took G = 8's AntMaze eval from 0.12 to 0.98. With G = 2's
  // ~1-2 m cells it changed little and lowered strict-protocol success (reach_radius.md).
  // 0: the code alone.
  double reach_radius = 0;
};

struct PlannerDecision {
  bool use_goal = true;  // true: chase the episode goal itself; false: chase `node`
  int node = -1;         // target node index when !use_goal
  SearchStatus status = SearchStatus::kUnreachable;  // status of the latest search
  bool replanned = false;                            // a search ran at this step
  bool random = false;  // act at random this step (explore_random_steps, recover_steps)
};

struct PlannerStats {
  long long searches = 0;           // searches run (first plan + replans)
  long long replans = 0;            // searches after the first in an episode
  long long failures = 0;           // searches that found no path
  long long limited = 0;            // of those, searches stopped by max_expansions / time_limit_ms
  long long edge_checks = 0;        // path edges checked against the geometry (cached per episode)
  long long motion_plans = 0;       // of those, OMPL queries (straight segment blocked)
  long long edges_blocked = 0;      // edges the geometry rejected
  long long edges_pruned = 0;       // edges pruned after failed traversals (prune_after)
  long long frontier_episodes = 0;  // episodes that targeted a frontier node (explore_frontier)
  long long frontier_hops = 0;      // further frontier nodes drawn on arrival (frontier_stay)
  long long sight_checks_failed = 0;  // waypoints given up for an earlier one (line_of_sight)
  long long random_phases = 0;        // episodes that explored at random (explore_random_steps)
  long long random_steps = 0;         // steps handed out as random ones (explore_random_steps)
  long long recoveries = 0;           // stalls met with random steps first (recover_steps)
  long long recover_steps = 0;        // steps handed out as random ones by those
  double search_seconds = 0;          // total wall time in search
  long long expanded = 0;             // nodes expanded in total
};

// Joins the graph's weakly connected components (over usable edges) where the geometry allows:
// node pairs from different components, nearest first, whose prototypes are at most
// max_distance apart and whose disc sweep is free get an edge each way (one observation with
// step gap `steps`), Kruskal-style, so each added pair merges two components. Returns the
// number of edges added. O(N^2 log N) in nodes.
int bridge_components(GoalGraph& graph, const Geometry& geometry, double max_distance, int steps);

class GraphPlanner {
 public:
  GraphPlanner(const GoalGraph& graph, PlannerSettings settings);

  // New episode towards `goal` (goal_dim values) whose code is goal_code. explore (may be null:
  // evaluation) draws the frontier episodes of explore_frontier.
  void reset(const CodeTuple& goal_code, const double* goal, Rng* explore = nullptr);
  // whether this episode targets a frontier node instead of the goal's node
  bool exploring() const { return exploring_; }
  // One decision for the agent's current code and achieved goal.
  PlannerDecision step(const CodeTuple& current, const double* achieved);

  // Check path edges against `geometry` (null: no check). It must outlive the planner.
  void set_geometry(const Geometry* geometry) { geometry_ = geometry; }
  const std::vector<int>& path() const { return path_; }
  int goal_node() const { return goal_node_; }
  const PlannerStats& stats() const { return stats_; }
  void reset_stats() { stats_ = {}; }

 private:
  const GoalGraph& graph_;
  PlannerSettings settings_;
  // the graph's adjacency for search, rebuilt when the graph has changed since (its revision):
  // also caches the O(E) heuristic scale, which each plan() recomputed before
  std::optional<SearchIndex> index_;
  int goal_node_ = -1;
  bool exploring_ = false;
  bool goal_beyond_ = false;        // the goal lies beyond its node (farther than frontier_radius)
  int random_left_ = 0;             // random steps left in this episode's phase
  bool random_done_ = false;        // the episode has had its random phase
  bool hop_after_random_ = false;   // the phase just ended: a frontier_stay episode hops on
  int recover_left_ = 0;            // random steps left in the current recovery (recover_steps)
  bool recovered_ = false;          // this stall has had its recovery: the next due step replans
  int recover_node_ = -1;           // the waypoint the agent stalled on (the steps' subgoal)
  int last_node_ = -1;              // the node of the last non-random decision (-1: the goal)
  bool goal_node_reached_ = false;  // reach_goal_node: the agent has been at the goal's node
  Rng* explore_ = nullptr;          // the exploration stream of this episode (null: evaluation)
  std::vector<int> path_;
  std::vector<double> prefix_cost_;  // cumulative path cost up to each path index
  int progress_ = 0;                 // furthest path index the agent has reached
  int since_progress_ = 0;
  bool planned_this_episode_ = false;
  SearchStatus last_status_ = SearchStatus::kUnreachable;
  const Geometry* geometry_ = nullptr;
  std::vector<char> blocked_;     // per edge: rejected by the geometry this episode
  std::vector<char> edge_state_;  // per edge: 0 unchecked, 1 stands, 2 rejected
  std::vector<int> failures_;     // per edge: failed traversals (kept across episodes)

  // training with explore_random_steps, and this episode has not had its random phase yet
  bool random_pending() const {
    return explore_ && settings_.explore_random_steps > 0 && !random_done_;
  }
  // index in path_ of the first edge the geometry rejects, or -1
  int first_rejected_edge(const std::vector<int>& path);
  PlannerStats stats_;

  // step() without its bookkeeping of the last handed-out node
  PlannerDecision decide(const CodeTuple& current, const double* achieved);

  void plan(int from);
};

}  // namespace dgrl
