// GraphPlanner on a hand-built chain of codes: waypoints within the horizon, progress, the goal
// handed out at the end, replans when stuck, search limits, and small graphs.
#include "planning/graph_planner.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "planning/geometry.h"

namespace dgrl {
namespace {

// Nodes {0} .. {n-1} at x = 0 .. n-1, edges i -> i+1 with cost 1 (one step each).
GoalGraph chain(int n) {
  GoalGraph g(2);
  for (int i = 0; i < n; ++i) {
    double p[2] = {static_cast<double>(i), 0};
    g.add_node({i}, p);
    if (i > 0) g.add_edge_observation({i - 1}, {i}, 1);
  }
  return g;
}

std::vector<double> at(int i) { return {static_cast<double>(i), 0}; }

TEST(GraphPlanner, HandsOutTheFarthestWaypointWithinTheHorizon) {
  GoalGraph g = chain(20);
  PlannerSettings s;
  s.horizon = 3;
  s.min_nodes = 2;
  GraphPlanner p(g, s);
  p.reset({19}, at(19).data());
  EXPECT_EQ(p.goal_node(), 19);
  PlannerDecision d = p.step({0}, at(0).data());
  EXPECT_TRUE(d.replanned);
  EXPECT_EQ(d.status, SearchStatus::kFound);
  EXPECT_FALSE(d.use_goal);
  EXPECT_EQ(d.node, 3);  // cost 3 ahead
  EXPECT_EQ(p.path().size(), 20u);
  d = p.step({2}, at(2).data());  // progress along the path moves the waypoint
  EXPECT_FALSE(d.replanned);
  EXPECT_EQ(d.node, 5);
  d = p.step({17}, at(17).data());  // the goal node is within the horizon: chase the goal
  EXPECT_TRUE(d.use_goal);
  d = p.step({19}, at(19).data());
  EXPECT_TRUE(d.use_goal);
  EXPECT_EQ(p.stats().searches, 1);
}

TEST(GraphPlanner, ReplansAfterStuckSteps) {
  GoalGraph g = chain(10);
  PlannerSettings s;
  s.horizon = 2;
  s.stuck_steps = 3;
  s.min_nodes = 2;
  GraphPlanner p(g, s);
  p.reset({9}, at(9).data());
  p.step({1}, at(1).data());
  int replans = 0;
  for (int t = 0; t < 8; ++t) replans += p.step({1}, at(1).data()).replanned;
  EXPECT_EQ(replans, 2);  // after 4 steps without progress, twice
  EXPECT_EQ(p.stats().replans, 2);
}

// reach_radius: an achieved goal near a later path node's prototype counts as reaching it, so
// the waypoint moves on though the agent's code is off the path.
TEST(GraphPlanner, NearALaterPathNodeCountsAsReachingIt) {
  GoalGraph g = chain(20);
  const double off_path[2] = {2.1, 0.9};  // a code beside the chain, on no path
  g.add_node({100}, off_path);
  PlannerSettings s;
  s.horizon = 3;
  s.min_nodes = 2;
  const double beside[2] = {2.1, 0.3};   // in code 100's cell, 0.32 from node 2
  const double between[2] = {4.5, 0.0};  // 0.5 from nodes 4 and 5: the first one ahead counts
  GraphPlanner codes_only(g, s);
  codes_only.reset({19}, at(19).data());
  EXPECT_EQ(codes_only.step({0}, at(0).data()).node, 3);
  EXPECT_EQ(codes_only.step({100}, beside).node, 3);  // off the path: no progress
  s.reach_radius = 0.5;
  GraphPlanner p(g, s);
  p.reset({19}, at(19).data());
  EXPECT_EQ(p.step({0}, at(0).data()).node, 3);
  EXPECT_EQ(p.step({100}, beside).node, 5);  // node 2 reached: the waypoint moves on
  EXPECT_EQ(p.step({100}, between).node, 7);
  EXPECT_EQ(p.step({100}, off_path).node, 7);  // near no later node: no progress
  s.reach_radius = -1;
  EXPECT_THROW(GraphPlanner(g, s), Error);
}

TEST(GraphPlanner, UnknownGoalCodeMapsToTheNearestNode) {
  GoalGraph g = chain(10);
  PlannerSettings s;
  s.min_nodes = 2;
  GraphPlanner p(g, s);
  std::vector<double> goal = {6.2, 0.3};
  p.reset({42}, goal.data());
  EXPECT_EQ(p.goal_node(), 6);
}

TEST(GraphPlanner, SmallGraphsAndSearchLimitsFallBackToTheGoal) {
  GoalGraph g = chain(50);
  PlannerSettings s;
  s.min_nodes = 100;  // the graph is too small to trust
  GraphPlanner small(g, s);
  small.reset({49}, at(49).data());
  EXPECT_TRUE(small.step({0}, at(0).data()).use_goal);
  EXPECT_EQ(small.stats().searches, 0);

  s.min_nodes = 2;
  s.max_expansions = 10;
  s.search = SearchAlgo::kDijkstra;
  GraphPlanner limited(g, s);
  limited.reset({49}, at(49).data());
  PlannerDecision d = limited.step({0}, at(0).data());
  EXPECT_EQ(d.status, SearchStatus::kLimitReached);
  EXPECT_TRUE(d.use_goal);
  EXPECT_EQ(limited.stats().failures, 1);
  EXPECT_EQ(limited.stats().limited, 1);
}

TEST(GraphPlanner, BadSettingsAreErrors) {
  GoalGraph g = chain(3);
  PlannerSettings s;
  s.max_expansions = -1;
  EXPECT_THROW(GraphPlanner(g, s), Error);
  s = PlannerSettings{};
  s.geometry = GeometryMode::kOctomap;
  EXPECT_NO_THROW(GraphPlanner(g, s));
  // the config's words are parsed once, through the names tables; "maze" was the old name of
  // map, removed
  EXPECT_THROW(parse_enum(search_algo_names(), "planner.search", "bfs"), Error);
  EXPECT_THROW(parse_enum(geometry_mode_names(), "planner.geometry", "maze"), Error);
}

}  // namespace
}  // namespace dgrl

namespace dgrl {
namespace {

// U-maze cells (configs/mazes/pointmaze-u.yaml) around the wall at y in [2, 6], x <= 6.
MazeSpec small_u_maze() {
  return parse_maze("cell_size: 4\ngrid: |\n  #####\n  #S..#\n  ###.#\n  #G..#\n  #####\n", "u");
}

// Nodes {0} .. {6} along the U's corridor from start to goal, edges i -> i+1 of 4 steps each.
constexpr double kAroundTheU[7][2] = {{0, 0}, {4, 0}, {8, 0}, {8, 4}, {8, 8}, {4, 8}, {0, 8}};
GoalGraph around_the_u() {
  GoalGraph g(2);
  for (int i = 0; i < 7; ++i) g.add_node({i}, kAroundTheU[i]);
  for (int i = 0; i + 1 < 7; ++i) g.add_edge_observation({i}, {i + 1}, 4);
  return g;
}

TEST(GraphPlanner, GeometryBlocksEdgesThroughWallsButKeepsCornerCuts) {
  MazeSpec m = small_u_maze();
  GoalGraph g = around_the_u();
  const auto& pts = kAroundTheU;
  g.add_edge_observation({0}, {6}, 1);  // a "teleport" through the wall: cheapest, and wrong
  g.add_edge_observation({1}, {3}, 5);  // (4,0) -> (8,4) clips the wall's corner at (6, 2)
  PlannerSettings s;
  s.min_nodes = 2;
  s.horizon = 0;
  GraphPlanner blind(g, s);
  blind.reset({6}, pts[6]);
  blind.step({0}, pts[0]);
  EXPECT_EQ(blind.path(), (std::vector<int>{0, 6}));

  auto geom = maze_geometry(m, 0.1);
  s.geometry = GeometryMode::kMap;
  GraphPlanner checked(g, s);
  checked.set_geometry(geom.get());
  checked.reset({6}, pts[6]);
  PlannerDecision d = checked.step({0}, pts[0]);
  EXPECT_EQ(d.status, SearchStatus::kFound);
  EXPECT_EQ(checked.path(), (std::vector<int>{0, 1, 3, 4, 5, 6}));  // corner cut kept
  EXPECT_EQ(checked.stats().edges_blocked, 1);
  EXPECT_GE(checked.stats().motion_plans, 2);  // both diagonal edges needed OMPL
  // with the only way around cut as well, there is no plan: the agent chases the goal
  g.add_edge_observation({0}, {6}, 1);
  s.max_geometry_replans = 0;
  GraphPlanner none_left(g, s);
  none_left.set_geometry(geom.get());
  none_left.reset({6}, pts[6]);
  EXPECT_TRUE(none_left.step({0}, pts[0]).use_goal);
}

// The ant hooks its legs on a wall's corner when its waypoint lies around it: with a geometry,
// the waypoint is the farthest one within the horizon that the agent sees (no option: every
// kept geometry result ran with it); without one, the horizon alone.
TEST(GraphPlanner, WaypointsAroundACornerGiveWayToOnesInSight) {
  MazeSpec m = small_u_maze();
  GoalGraph g = around_the_u();
  const auto& pts = kAroundTheU;
  PlannerSettings s;
  s.min_nodes = 2;
  s.horizon = 8;  // two nodes ahead
  auto geom = maze_geometry(m, 0.1);
  s.geometry = GeometryMode::kMap;
  const double near_corner[2] = {4, 1};  // at node 1; node 3 (8, 4) lies behind the corner (6, 2)
  for (bool sight : {false, true}) {
    GraphPlanner p(g, s);
    p.set_geometry(sight ? geom.get() : nullptr);
    p.reset({6}, pts[6]);
    p.step({0}, pts[0]);
    PlannerDecision d = p.step({1}, near_corner);
    EXPECT_EQ(d.node, sight ? 2 : 3);
    EXPECT_EQ(p.stats().sight_checks_failed, sight ? 1 : 0);
    // in the open it still looks as far as the horizon: from (8, 0) on to (8, 8)
    d = p.step({2}, pts[2]);
    EXPECT_EQ(d.node, 4);
  }
}

TEST(GraphPlanner, PrunesAnEdgeTheAgentFailsToTraverseAndReplansAroundIt) {
  // two routes from 0 to 3: 0 -> 1 -> 3 (cost 2) and 0 -> 2 -> 3 (cost 4)
  GoalGraph g(2);
  for (int i = 0; i < 4; ++i) {
    double p[2] = {static_cast<double>(i), 0};
    g.add_node({i}, p);
  }
  g.add_edge_observation({0}, {1}, 1);
  g.add_edge_observation({1}, {3}, 1);
  g.add_edge_observation({0}, {2}, 2);
  g.add_edge_observation({2}, {3}, 2);
  PlannerSettings s;
  s.horizon = 0.5;  // hand out the next node
  s.stuck_steps = 2;
  s.min_nodes = 2;
  s.prune_after = 1;
  GraphPlanner p(g, s);
  p.reset({3}, at(3).data());
  PlannerDecision d = p.step({0}, at(0).data());
  EXPECT_EQ(d.node, 1);
  d = p.step({1}, at(1).data());  // reached 1; now 1 -> 3 is tried
  EXPECT_EQ(p.path(), (std::vector<int>{0, 1, 3}));
  // stuck at 1: the edge 1 -> 3 failed once and is pruned; from 1 the only way is back via 0
  for (int t = 0; t < 3; ++t) d = p.step({1}, at(1).data());
  EXPECT_TRUE(d.replanned);
  EXPECT_EQ(p.stats().edges_pruned, 1);
  EXPECT_TRUE(p.path().empty());  // no path from 1 any more (there is no edge 1 -> 0)
  // the pruned edge stays out in the next episode: from 0 the plan takes the long route
  p.reset({3}, at(3).data());
  p.step({0}, at(0).data());
  EXPECT_EQ(p.path(), (std::vector<int>{0, 2, 3}));
  // without pruning the same stall only replans along the same edge
  s.prune_after = 0;
  GraphPlanner q(g, s);
  q.reset({3}, at(3).data());
  q.step({0}, at(0).data());
  q.step({1}, at(1).data());
  for (int t = 0; t < 3; ++t) q.step({1}, at(1).data());
  EXPECT_EQ(q.stats().edges_pruned, 0);
  EXPECT_EQ(q.path(), (std::vector<int>{1, 3}));
}

}  // namespace
}  // namespace dgrl
