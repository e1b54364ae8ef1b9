// GraphPlanner on a hand-built chain of codes: waypoints within the horizon, progress, the goal
// handed out at the end, replans when stuck, search limits, and small graphs.
#include "planning/graph_planner.h"

#include <gtest/gtest.h>

#include "core/error.h"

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
