// Geometry: FCL against the maze's walls and against an OctoMap learned from visited points; the
// exact capsule sweep agrees with dense sampling of the segment.
#include "planning/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/rng.h"

namespace dgrl {
namespace {

// HRAC's U-maze at cell 4 (configs/mazes/pointmaze-u.yaml): start (0,0), goal (0,8), the wall
// between them spans x in [-2, 6] at y in [2, 6].
MazeSpec u_maze() {
  return parse_maze("cell_size: 4\ngrid: |\n  #####\n  #S..#\n  ###.#\n  #G..#\n  #####\n", "u");
}

TEST(Geometry, MazeWallsBlockDiscsAndSweeps) {
  auto g = maze_geometry(u_maze(), 1.0);
  EXPECT_EQ(g->name(), "map");
  EXPECT_TRUE(g->free(0, 0));
  EXPECT_TRUE(g->free(8, 8));
  EXPECT_FALSE(g->free(0, 4));    // inside the middle wall
  EXPECT_FALSE(g->free(-5, 0));   // inside the border
  EXPECT_FALSE(g->free(0, 1.2));  // the disc of radius 1 reaches the wall at y = 2
  EXPECT_TRUE(maze_geometry(u_maze(), 0.5)->free(0, 1.2));
  EXPECT_FALSE(g->free(100, 0));  // out of bounds
  EXPECT_TRUE(g->motion_free(0, 0, 8, 0));
  EXPECT_TRUE(g->motion_free(8, 0, 8, 8));
  EXPECT_FALSE(g->motion_free(0, 0, 0, 8));  // through the wall
  EXPECT_FALSE(g->motion_free(0, 0, 8, 8));  // clips the wall's corner
  EXPECT_TRUE(g->motion_free(3, 3, 3, 3) == g->free(3, 3));
  EXPECT_THROW(maze_geometry(u_maze(), -1), Error);
}

TEST(Geometry, SweepAgreesWithDenseSampling) {
  const double r = 0.6;
  auto g = maze_geometry(u_maze(), r);
  auto fat = maze_geometry(u_maze(), r + 0.02);
  Rng rng(3);
  int both_free = 0, both_hit = 0;
  for (int k = 0; k < 400; ++k) {
    double ax = rng.uniform(-2, 10), ay = rng.uniform(-2, 10);
    double bx = rng.uniform(-2, 10), by = rng.uniform(-2, 10);
    bool sampled = true;
    for (int i = 0; i <= 2000 && sampled; ++i) {
      double t = i / 2000.0;
      sampled = g->free(ax + t * (bx - ax), ay + t * (by - ay));
    }
    bool exact = g->motion_free(ax, ay, bx, by);
    // sampling can only miss a graze between samples, which a slightly fatter disc then hits
    if (!sampled) {
      EXPECT_FALSE(exact) << ax << "," << ay << " -> " << bx << "," << by;
    }
    if (sampled && !exact) {
      EXPECT_FALSE(fat->motion_free(ax, ay, bx, by));
    }
    both_free += sampled && exact;
    both_hit += !sampled && !exact;
  }
  EXPECT_GT(both_free, 20);
  EXPECT_GT(both_hit, 100);
}

TEST(Geometry, OccupancyFromVisitedPointsTrustsOnlyVisitedSpace) {
  MazeSpec m = u_maze();
  // visit every free cell but the goal cell (centre (0, 8)), on a 0.25 lattice
  std::vector<double> pts;
  for (double x = -2; x <= 10; x += 0.25)
    for (double y = -2; y <= 10; y += 0.25)
      if (m.point_free(x, y, 0.1) && !(x < 2 && y > 6)) {
        pts.push_back(x);
        pts.push_back(y);
      }
  OccupancySettings s;
  s.resolution = 0.5;
  s.radius = 0.1;
  s.dilate = 0;
  auto g = occupancy_geometry(pts.data(), static_cast<int>(pts.size() / 2), 2, m.bounds(), s);
  EXPECT_EQ(g->name(), "octomap");
  EXPECT_TRUE(g->free(0, 0));
  EXPECT_TRUE(g->free(8, 4));
  EXPECT_FALSE(g->free(0, 4));  // a wall: never visited
  EXPECT_FALSE(g->free(0, 8));  // free in the maze, but never visited
  EXPECT_TRUE(g->motion_free(0, 0, 8, 0));
  EXPECT_FALSE(g->motion_free(0, 0, 0, 8));
  EXPECT_THROW(occupancy_geometry(pts.data(), 0, 2, m.bounds(), s), Error);
  double bad[2] = {NAN, 0};
  EXPECT_THROW(occupancy_geometry(bad, 1, 2, m.bounds(), s), Error);

  // the grid alone rebuilds the same map (what a checkpoint keeps), through its JSON too
  OccupancyGrid grid =
      occupancy_grid(pts.data(), static_cast<int>(pts.size() / 2), 2, m.bounds(), s);
  OccupancyGrid back = OccupancyGrid::from_json(grid.to_json(), "ckpt.bin");
  EXPECT_EQ(back.visited, grid.visited);
  EXPECT_EQ(back.nx, grid.nx);
  EXPECT_EQ(back.ny, grid.ny);
  auto rebuilt = occupancy_geometry(back, s);
  for (double x = -2; x <= 10; x += 0.7)
    for (double y = -2; y <= 10; y += 0.7) {
      EXPECT_EQ(rebuilt->free(x, y), g->free(x, y)) << x << "," << y;
      EXPECT_EQ(rebuilt->motion_free(0, 0, x, y), g->motion_free(0, 0, x, y)) << x << "," << y;
    }
  EXPECT_THROW(OccupancyGrid::from_json("{\"nx\": 2}", "ckpt.bin"), Error);
  std::string cut = grid.to_json();
  cut.replace(cut.find("\"ny\":"), 5, "\"ny\":1");  // rows no longer match ny
  EXPECT_THROW(OccupancyGrid::from_json(cut, "ckpt.bin"), Error);
}

}  // namespace
}  // namespace dgrl
