// OMPL motion planning over a Geometry: exact paths whose every segment is free, typed statuses
// for impossible queries, time limits kept, approximate solutions never returned as solutions.
#include "planning/motion_planner.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace dgrl {
namespace {

MazeSpec u_maze() {
  return parse_maze("cell_size: 4\ngrid: |\n  #####\n  #S..#\n  ###.#\n  #G..#\n  #####\n", "u");
}

// A free pocket (row 1, col 5) that no corridor reaches.
MazeSpec pocket_maze() {
  return parse_maze("cell_size: 4\ngrid: |\n  #######\n  #S..#.#\n  #######\n", "pocket");
}

TEST(MotionPlanner, FindsAnExactPathAroundTheWall) {
  set_motion_seed(1);
  auto g = maze_geometry(u_maze(), 1.0);
  MotionSettings s;
  s.time_limit = 1.0;
  MotionPlan p = plan_motion(*g, {0, 0}, {0, 8}, s);
  ASSERT_EQ(p.status, MotionStatus::kExact) << to_string(p.status);
  ASSERT_TRUE(static_cast<bool>(p));
  ASSERT_GE(p.path.size(), 3u);  // it must turn around the wall
  EXPECT_NEAR(p.path.front()[0], 0, 1e-9);
  EXPECT_NEAR(p.path.back()[1], 8, 1e-6);
  for (size_t i = 1; i < p.path.size(); ++i)
    EXPECT_TRUE(g->motion_free(p.path[i - 1][0], p.path[i - 1][1], p.path[i][0], p.path[i][1]));
  // going around needs x >= 7 (wall end 6 + radius 1): at least 2 * hypot(7, 4)
  EXPECT_GE(p.length, 2 * std::hypot(7.0, 4.0) - 1e-6);
  EXPECT_LE(p.length, 40);
}

TEST(MotionPlanner, ImpossibleEndpointsAreReportedAtOnce) {
  auto g = maze_geometry(u_maze(), 1.0);
  MotionSettings s;
  s.time_limit = 5.0;
  MotionPlan a = plan_motion(*g, {0, 4}, {0, 8}, s);
  EXPECT_EQ(a.status, MotionStatus::kInvalidStart);
  EXPECT_LT(a.seconds, 1.0);  // answered without planning, far below the 5 s limit
  MotionPlan b = plan_motion(*g, {0, 0}, {-5, 0}, s);
  EXPECT_EQ(b.status, MotionStatus::kInvalidGoal);
  EXPECT_TRUE(b.path.empty());
}

TEST(MotionPlanner, UnreachableGoalKeepsTheTimeLimitAndIsNoSolution) {
  auto g = maze_geometry(pocket_maze(), 0.5);
  ASSERT_TRUE(g->free(16, 0));  // the pocket itself is free
  for (const char* planner : {"rrtconnect", "rrtstar"}) {
    MotionSettings s;
    s.planner = planner;
    s.time_limit = 0.2;
    MotionPlan p = plan_motion(*g, {0, 0}, {16, 0}, s);
    EXPECT_FALSE(static_cast<bool>(p)) << planner;
    EXPECT_TRUE(p.path.empty()) << planner;
    EXPECT_TRUE(p.status == MotionStatus::kTimeout || p.status == MotionStatus::kApproximate)
        << planner << " " << to_string(p.status);
    EXPECT_LT(p.seconds, 0.2 * 3 + 0.2) << planner;  // the limit, with room for a busy machine
  }
  // RRT* keeps its closest approach, which OMPL calls an approximate solution: not a path
  MotionSettings s;
  s.planner = "rrtstar";
  s.time_limit = 0.2;
  EXPECT_EQ(plan_motion(*g, {0, 0}, {16, 0}, s).status, MotionStatus::kApproximate);
}

TEST(MotionPlanner, BadSettingsAreErrors) {
  MotionSettings s;
  s.planner = "rrt-nope";
  EXPECT_THROW(validate(s, "cfg"), Error);
  s = MotionSettings{};
  s.time_limit = 0;
  EXPECT_THROW(validate(s, "cfg"), Error);
}

TEST(MotionPlanner, GeodesicOracleIsExactAndNearTheShortestPath) {
  set_motion_seed(1);
  auto g = maze_geometry(u_maze(), 0.5);
  // around the wall of the U: the shortest path hugs the inflated corner at (6.5, 2) and (6.5, 6)
  const double shortest = std::hypot(6.5, 2) + 4 + std::hypot(6.5, 2);
  double d = geodesic_length(*g, {0, 0}, {0, 8}, 0.2);
  EXPECT_GE(d, shortest - 1e-6);
  EXPECT_LE(d, 1.15 * shortest);
  EXPECT_EQ(geodesic_length(*g, {0, 0}, {0, 4}), 0);  // the goal is inside the wall
  // a cost threshold stops PRM* at the first good-enough path instead of at the time limit
  MotionSettings s;
  s.planner = "prmstar";
  s.time_limit = 2.0;
  s.cost_threshold = 3 * shortest;
  MotionPlan p = plan_motion(*g, {0, 0}, {0, 8}, s);
  ASSERT_TRUE(static_cast<bool>(p)) << to_string(p.status);
  EXPECT_LT(p.seconds, 1.0);
  s.cost_threshold = -1;
  EXPECT_THROW(validate(s, "test"), Error);
}

}  // namespace
}  // namespace dgrl
