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

// recover_steps: a stall is met first with random steps (evaluation too: no exploration stream
// needed), with the stalled waypoint as their subgoal; still stuck after them, the planner
// replans; progress along the path gives the next stall its own recovery.
TEST(GraphPlanner, AStallIsMetWithRandomStepsBeforeTheReplan) {
  GoalGraph g = chain(10);
  PlannerSettings s;
  s.horizon = 2;
  s.stuck_steps = 3;
  s.min_nodes = 2;
  s.recover_steps = 2;
  GraphPlanner p(g, s);
  p.reset({9}, at(9).data());
  p.step({1}, at(1).data());  // the first plan
  std::vector<int> random, replanned;
  for (int t = 0; t < 8; ++t) {
    PlannerDecision d = p.step({1}, at(1).data());
    random.push_back(d.random);
    replanned.push_back(d.replanned);
    if (d.random) {
      EXPECT_FALSE(d.use_goal);
      EXPECT_EQ(d.node, 3);  // the waypoint it stalled on (horizon 2 ahead of node 1)
    }
  }
  EXPECT_EQ(random, (std::vector<int>{0, 0, 0, 1, 1, 0, 0, 0}));
  EXPECT_EQ(replanned, (std::vector<int>{0, 0, 0, 0, 0, 1, 0, 0}));
  EXPECT_EQ(p.stats().recoveries, 1);
  EXPECT_EQ(p.stats().recover_steps, 2);
  // a second stall's random steps carry the agent on to a later path node: no replan, and the
  // stall after that gets its own recovery instead of an immediate replan
  EXPECT_FALSE(p.step({1}, at(1).data()).random);  // stuck_steps not yet exceeded
  EXPECT_TRUE(p.step({1}, at(1).data()).random);
  EXPECT_TRUE(p.step({1}, at(1).data()).random);
  PlannerDecision on = p.step({3}, at(3).data());
  EXPECT_FALSE(on.random);
  EXPECT_FALSE(on.replanned);
  std::vector<int> later;
  for (int t = 0; t < 6; ++t) later.push_back(p.step({3}, at(3).data()).random);
  EXPECT_EQ(later, (std::vector<int>{0, 0, 0, 1, 1, 0}));
  EXPECT_EQ(p.stats().recoveries, 3);
  s.recover_steps = -1;
  EXPECT_THROW(GraphPlanner(g, s), Error);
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

// explore_frontier: with an exploration stream, that share of episodes targets a node drawn by
// 1 / (visits within frontier_radius): the isolated node at the edge, not a rarely hit code in
// the middle of the well-visited chain; then the goal is handed out there. Without the stream
// (evaluation) or at 0 the goal's node, with the stream untouched.
TEST(GraphPlanner, FrontierEpisodesTargetTheEdgeOfWhatWasVisited) {
  GoalGraph g = chain(10);
  for (int i = 0; i < 10; ++i)
    for (int k = 0; k < 999; ++k) g.add_node({i}, at(i).data());  // 1000 visits each
  std::vector<double> middle = {4.5, 0}, edge = {20, 0};
  g.add_node({10}, middle.data());  // a code hit once, inside the visited chain
  for (int k = 0; k < 10; ++k) g.add_node({11}, edge.data());  // 10 visits, far from the rest
  g.add_edge_observation({9}, {11}, 11);
  PlannerSettings s;
  s.min_nodes = 2;
  s.explore_frontier = 0.5;
  GraphPlanner p(g, s);
  std::vector<double> goal = at(2);
  Rng rng(5);
  int frontier = 0, at_edge = 0, at_middle = 0;
  for (int e = 0; e < 400; ++e) {
    p.reset({2}, goal.data(), &rng);
    if (p.exploring()) {
      ++frontier;
      at_edge += p.goal_node() == 11;
      at_middle += p.goal_node() == 10;
    } else {
      EXPECT_EQ(p.goal_node(), 2);
    }
  }
  EXPECT_NEAR(frontier / 400.0, 0.5, 0.1);
  EXPECT_GT(at_edge, 0.9 * frontier);  // weight 1/10 against ~1/3000 for each chain node
  EXPECT_LT(at_middle, 0.05 * frontier);
  EXPECT_EQ(p.stats().frontier_episodes, frontier);
  // at the frontier node the planner hands out the episode's goal
  while (!p.exploring()) p.reset({2}, goal.data(), &rng);
  EXPECT_TRUE(p.step({p.goal_node()}, g.node(p.goal_node()).mean_goal.data()).use_goal);

  p.reset({2}, goal.data(), nullptr);  // evaluation
  EXPECT_FALSE(p.exploring());
  EXPECT_EQ(p.goal_node(), 2);
  s.explore_frontier = 0;
  GraphPlanner off(g, s);
  Rng a(9), b(9);
  off.reset({2}, goal.data(), &a);
  EXPECT_EQ(a.uniform(), b.uniform());  // no draw was taken
  s.explore_frontier = 1.5;
  EXPECT_THROW(GraphPlanner(g, s), Error);
  s.explore_frontier = 0.5;
  s.frontier_radius = 0;
  EXPECT_THROW(GraphPlanner(g, s), Error);
}

// chain(10) with 1000 visits per node, then the rare frontier: {11} at far_a and {12} at far_b
// (2 apart, edges both ways, reached from {9}) and {13} at farther (18 steps on from {12}).
const double far_a[2] = {20, 0}, far_b[2] = {22, 0}, farther[2] = {40, 0};
GoalGraph frontier_graph() {
  GoalGraph g = chain(10);
  for (int i = 0; i < 10; ++i)
    for (int k = 0; k < 999; ++k) g.add_node({i}, at(i).data());
  for (int k = 0; k < 10; ++k) {
    g.add_node({11}, far_a);
    g.add_node({12}, far_b);
    g.add_node({13}, farther);
  }
  g.add_edge_observation({9}, {11}, 11);
  g.add_edge_observation({11}, {12}, 2);
  g.add_edge_observation({12}, {11}, 2);
  g.add_edge_observation({12}, {13}, 18);
  return g;
}

TEST(GraphPlanner, FrontierStayGoesOnToTheNextFrontierNodeNearby) {
  GoalGraph g = frontier_graph();
  PlannerSettings s;
  s.min_nodes = 2;
  s.explore_frontier = 1;
  s.frontier_stay = true;
  s.frontier_reach = 4;
  GraphPlanner p(g, s);
  const int a = g.find({11}), b = g.find({12});
  std::vector<double> goal = at(2);
  Rng rng(3);
  do p.reset({2}, goal.data(), &rng);
  while (p.goal_node() != a);
  // on the way, the frontier node itself is the target, not the episode's goal
  PlannerDecision d = p.step({9}, at(9).data());
  EXPECT_FALSE(d.use_goal);
  EXPECT_EQ(d.node, a);
  // there, the next one is drawn within reach: 12 (13 is 20 away, the chain 11 or more)
  d = p.step({11}, far_a);
  EXPECT_EQ(p.goal_node(), b);
  EXPECT_FALSE(d.use_goal);
  EXPECT_EQ(d.node, b);
  EXPECT_EQ(p.stats().frontier_hops, 1);
  d = p.step({12}, far_b);
  EXPECT_EQ(p.goal_node(), a);
  EXPECT_EQ(p.stats().frontier_hops, 2);
  EXPECT_EQ(p.stats().replans, 0);  // new targets, not replans
  // without it the planner hands out the episode's goal there (and on the last leg)
  s.frontier_stay = false;
  GraphPlanner q(g, s);
  do q.reset({2}, goal.data(), &rng);
  while (q.goal_node() != a);
  EXPECT_TRUE(q.step({9}, at(9).data()).use_goal);
  EXPECT_TRUE(q.step({11}, far_a).use_goal);
  EXPECT_EQ(q.stats().frontier_hops, 0);
}

TEST(GraphPlanner, ExploresAtRandomOnArrivingAtTheEdgeOfTheGraph) {
  GoalGraph g = chain(10);
  PlannerSettings s;
  s.min_nodes = 2;
  s.horizon = 3;
  s.explore_random_steps = 3;
  GraphPlanner p(g, s);
  Rng rng(5);
  // a goal beyond the graph maps to the last node, 21 from it: the edge
  const double beyond[2] = {30, 0};
  p.reset({30}, beyond, &rng);
  EXPECT_EQ(p.goal_node(), 9);
  PlannerDecision d = p.step({5}, at(5).data());
  EXPECT_FALSE(d.random);
  EXPECT_EQ(d.node, 8);
  // the last leg chases the edge node itself, not the goal beyond it
  d = p.step({6}, at(6).data());
  EXPECT_FALSE(d.use_goal);
  EXPECT_EQ(d.node, 9);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(p.step({9}, at(9).data()).random) << k;
  d = p.step({9}, at(9).data());  // then the goal again, and only one phase per episode
  EXPECT_FALSE(d.random);
  EXPECT_TRUE(d.use_goal);
  p.step({8}, at(8).data());
  EXPECT_FALSE(p.step({9}, at(9).data()).random);
  EXPECT_EQ(p.stats().random_phases, 1);
  EXPECT_EQ(p.stats().random_steps, 3);
  // a goal its node stands for is no edge; nor is anything during evaluation (no stream)
  p.reset({4}, at(4).data(), &rng);
  EXPECT_FALSE(p.step({4}, at(4).data()).random);
  p.reset({30}, beyond, nullptr);
  EXPECT_TRUE(p.step({7}, at(7).data()).use_goal);
  EXPECT_FALSE(p.step({9}, at(9).data()).random);
  EXPECT_EQ(p.stats().random_phases, 1);
  // arriving near the edge node counts too: within frontier_radius (2) of its prototype
  p.reset({30}, beyond, &rng);
  EXPECT_FALSE(p.step({6}, at(6).data()).random);
  EXPECT_TRUE(p.step({7}, at(7).data()).random);
  // a frontier episode explores at its frontier node
  s.explore_frontier = 1;
  GraphPlanner f(g, s);
  f.reset({4}, at(4).data(), &rng);
  const int node = f.goal_node();
  EXPECT_TRUE(f.step(g.node(node).code, g.node(node).mean_goal.data()).random);
  s.explore_random_steps = -1;
  EXPECT_THROW(GraphPlanner(g, s), Error);
}

// reach_goal_node: a goal beyond the graph is handed out only near its node; before that the
// node itself is the last waypoint. A goal its node stands for is handed out as before.
TEST(GraphPlanner, AGoalBeyondTheGraphIsChasedOnlyFromItsNode) {
  GoalGraph g = chain(10);
  PlannerSettings s;
  s.min_nodes = 2;
  s.horizon = 3;
  const double beyond[2] = {30, 0};
  GraphPlanner plain(g, s);
  plain.reset({30}, beyond);
  EXPECT_TRUE(plain.step({6}, at(6).data()).use_goal);  // node 9 within the horizon
  s.reach_goal_node = true;
  GraphPlanner p(g, s);
  p.reset({30}, beyond);
  EXPECT_EQ(p.goal_node(), 9);
  PlannerDecision d = p.step({6}, at(6).data());
  EXPECT_FALSE(d.use_goal);
  EXPECT_EQ(d.node, 9);
  EXPECT_TRUE(p.step({7}, at(7).data()).use_goal);  // within frontier_radius (2) of node 9
  EXPECT_TRUE(p.step({6}, at(6).data()).use_goal);  // it has been there: the goal from now on
  p.reset({4}, at(4).data());
  EXPECT_TRUE(p.step({2}, at(2).data()).use_goal);
}

TEST(GraphPlanner, AfterTheRandomPhaseAFrontierStayEpisodePlansOnFromWhereItIs) {
  GoalGraph g = frontier_graph();
  PlannerSettings s;
  s.min_nodes = 2;
  s.explore_frontier = 1;
  s.frontier_stay = true;
  s.explore_random_steps = 2;
  GraphPlanner p(g, s);
  const int a = g.find({11}), b = g.find({12});
  Rng rng(3);
  std::vector<double> goal = at(2);
  do p.reset({2}, goal.data(), &rng);
  while (p.goal_node() != a);
  EXPECT_EQ(p.step({9}, at(9).data()).node, a);
  PlannerDecision d = p.step({11}, far_a);  // arrived: the random phase, its node the subgoal
  EXPECT_TRUE(d.random);
  EXPECT_EQ(d.node, a);
  EXPECT_TRUE(p.step({11}, far_a).random);
  // the phase is over: it hops on to the next frontier node near where the random steps left it,
  // with a fresh plan (no replan counted), and no second phase
  d = p.step({11}, far_a);
  EXPECT_FALSE(d.random);
  EXPECT_EQ(p.goal_node(), b);
  EXPECT_EQ(p.stats().frontier_hops, 1);
  EXPECT_EQ(p.stats().replans, 0);
  EXPECT_FALSE(p.step({12}, far_b).random);
  EXPECT_EQ(p.stats().random_phases, 1);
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
  s.search = "dijkstra";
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
  s.search = "bfs";
  EXPECT_THROW(GraphPlanner(g, s), Error);
  s = PlannerSettings{};
  s.max_expansions = -1;
  EXPECT_THROW(GraphPlanner(g, s), Error);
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
  s.geometry = "maze";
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
// the waypoint is the farthest one within the horizon that the agent sees.
TEST(GraphPlanner, WaypointsAroundACornerGiveWayToOnesInSight) {
  MazeSpec m = small_u_maze();
  GoalGraph g = around_the_u();
  const auto& pts = kAroundTheU;
  PlannerSettings s;
  s.min_nodes = 2;
  s.horizon = 8;  // two nodes ahead
  auto geom = maze_geometry(m, 0.1);
  s.geometry = "map";
  const double near_corner[2] = {4, 1};  // at node 1; node 3 (8, 4) lies behind the corner (6, 2)
  for (bool sight : {false, true}) {
    s.line_of_sight = sight;
    GraphPlanner p(g, s);
    p.set_geometry(geom.get());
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

TEST(GraphPlanner, GeometryBridgesComponentsOnlyThroughFreeSpace) {
  // U-maze (cells of 4): corridor y = 0 and y = 8, joined at x = 8; wall x in [-2, 6], y in [2, 6]
  MazeSpec maze =
      parse_maze("cell_size: 4\ngrid: |\n  #####\n  #S..#\n  ###.#\n  #G..#\n  #####\n", "u");
  auto geo = maze_geometry(maze, 0.2);
  GoalGraph g(2);
  auto node = [&](int code, double x, double y) {
    double p[2] = {x, y};
    g.add_node({code}, p);
  };
  node(0, 0, 0);  // component A: the bottom corridor's left end
  node(1, 4, 0);
  node(2, 0, 8);  // component B: the top corridor's left end, 8 away through the wall
  node(3, 8, 0);  // component C: the corner, 4 from node 1 through free space
  g.add_edge_observation({0}, {1}, 3);
  g.add_edge_observation({1}, {0}, 3);
  EXPECT_EQ(g.connected_components(), 3);
  EXPECT_EQ(bridge_components(g, *geo, 9.0, 5), 2);  // 1 <-> 3 only: 0 <-> 2 crosses the wall
  EXPECT_GE(g.find_edge(1, 3), 0);
  EXPECT_GE(g.find_edge(3, 1), 0);
  EXPECT_EQ(g.find_edge(0, 2), -1);
  EXPECT_EQ(g.connected_components(), 2);
  EXPECT_EQ(bridge_components(g, *geo, 0, 5), 0);  // off
}

}  // namespace
}  // namespace dgrl
