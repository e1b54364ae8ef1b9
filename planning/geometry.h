#pragma once
// Geometry: free-space questions the planner asks in goal coordinates (world x, y), for a disc
// agent of radius r, answered by FCL.
//   maze_geometry:      the privileged map, one FCL box per wall of a MazeSpec;
//   occupancy_geometry: an OctoMap learned from replay: cells the agent's achieved goals visited
//                       are free, every other cell inside the bounds is occupied (space the agent
//                       never reached is not trusted). No map is needed.
// motion_free() is exact for the disc: the swept volume of a disc moving along a segment is a
// capsule, checked in one FCL query (with FCL 0.7, ~30x faster than continuousCollide and,
// unlike sampling the segment, it cannot cut a wall corner).
#include <memory>
#include <string>
#include <vector>

#include "core/maze_spec.h"

namespace dgrl {

class Geometry {
 public:
  virtual ~Geometry() = default;
  // true if the disc centred at (x, y) overlaps no obstacle and lies inside bounds()
  virtual bool free(double x, double y) const = 0;
  // true if the disc moving on the straight segment (ax, ay) -> (bx, by) touches no obstacle
  virtual bool motion_free(double ax, double ay, double bx, double by) const = 0;
  virtual Rect bounds() const = 0;
  virtual double radius() const = 0;
  virtual std::string name() const = 0;  // "map" or "octomap"
};

// Walls of `maze` (wall cells and extra walls) as FCL boxes. radius >= 0.
std::unique_ptr<Geometry> maze_geometry(const MazeSpec& maze, double radius);

struct OccupancySettings {
  double resolution = 0.5;  // OctoMap voxel size (world units); a visited point frees its voxel
  double radius = 0.1;      // agent disc radius used against the occupied voxels
  int dilate = 1;           // voxels around each visited one also marked free (fills sparse data)
};

// The cells of a grid over `bounds` (cell size = resolution) that the visited points freed,
// dilation included: all an occupancy geometry is built from, so a checkpoint keeps it exactly
// (the replay it came from may have moved on, or evicted those points, by then).
struct OccupancyGrid {
  Rect bounds;
  double resolution = 0.5;
  int nx = 0, ny = 0;
  std::vector<char> visited;  // nx * ny, row-major in y: 1 where a visited point freed the cell
  // JSON {bounds, resolution, nx, ny, rows}: rows of '0'/'1', one string per grid row
  std::string to_json() const;
  // where: the file the JSON came from, for errors
  static OccupancyGrid from_json(const std::string& text, const std::string& where);
};

// The grid of n visited points (row-major, `dim` values each; x and y are the first two) inside
// `bounds`. Throws dgrl::Error on bad settings, n < 1 or non-finite points.
OccupancyGrid occupancy_grid(const double* points, int n, int dim, const Rect& bounds,
                             const OccupancySettings& s);
// OctoMap of the grid: visited cells free, every other cell occupied; s.radius is the disc.
std::unique_ptr<Geometry> occupancy_geometry(const OccupancyGrid& grid, const OccupancySettings& s);
// occupancy_geometry(occupancy_grid(points, ...), s)
std::unique_ptr<Geometry> occupancy_geometry(const double* points, int n, int dim,
                                             const Rect& bounds, const OccupancySettings& s);

}  // namespace dgrl
