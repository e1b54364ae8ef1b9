#include "planning/geometry.h"

#include <fcl/fcl.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/error.h"

namespace dgrl {
namespace {

using fcl::CollisionObjectd;

// Everything FCL needs for one static scene: obstacles in a broadphase manager, queried with a
// sphere (a point) or a capsule (a segment) lying in the z = 0 plane.
class FclScene : public Geometry {
 public:
  FclScene(std::string name, Rect bounds, double radius)
      : name_(std::move(name)), bounds_(bounds), r_(radius) {}

  void add(std::shared_ptr<fcl::CollisionGeometryd> geom, const fcl::Transform3d& tf) {
    objects_.push_back(std::make_unique<CollisionObjectd>(std::move(geom), tf));
  }
  void finish() {
    std::vector<CollisionObjectd*> raw;
    for (auto& o : objects_) raw.push_back(o.get());
    manager_.registerObjects(raw);
    manager_.setup();
  }

  bool free(double x, double y) const override {
    if (!inside(x, y)) return false;
    if (r_ <= 0) return !hits(std::make_shared<fcl::Sphered>(1e-9), translation(x, y));
    return !hits(std::make_shared<fcl::Sphered>(r_), translation(x, y));
  }

  bool motion_free(double ax, double ay, double bx, double by) const override {
    if (!inside(ax, ay) || !inside(bx, by)) return false;
    const double dx = bx - ax, dy = by - ay, len = std::hypot(dx, dy);
    if (len < 1e-12) return free(ax, ay);
    // the capsule's axis is its local z: turn z onto the x axis, then onto the segment
    fcl::Transform3d tf = translation(0.5 * (ax + bx), 0.5 * (ay + by));
    tf.linear() = (Eigen::AngleAxisd(std::atan2(dy, dx), Eigen::Vector3d::UnitZ()) *
                   Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))
                      .toRotationMatrix();
    return !hits(std::make_shared<fcl::Capsuled>(std::max(r_, 1e-9), len), tf);
  }

  Rect bounds() const override { return bounds_; }
  double radius() const override { return r_; }
  std::string name() const override { return name_; }

 private:
  std::string name_;
  Rect bounds_;
  double r_;
  std::vector<std::unique_ptr<CollisionObjectd>> objects_;
  // collide() is logically const; FCL's manager API is not
  mutable fcl::DynamicAABBTreeCollisionManagerd manager_;

  static fcl::Transform3d translation(double x, double y) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = Eigen::Vector3d(x, y, 0);
    return tf;
  }
  bool inside(double x, double y) const {
    return std::isfinite(x) && std::isfinite(y) && x >= bounds_.x_min && x <= bounds_.x_max &&
           y >= bounds_.y_min && y <= bounds_.y_max;
  }
  bool hits(std::shared_ptr<fcl::CollisionGeometryd> shape, const fcl::Transform3d& tf) const {
    CollisionObjectd query(std::move(shape), tf);
    fcl::DefaultCollisionData<double> data;
    manager_.collide(&query, &data, fcl::DefaultCollisionFunction<double>);
    return data.result.isCollision();
  }
};

}  // namespace

std::unique_ptr<Geometry> maze_geometry(const MazeSpec& maze, double radius) {
  if (!(radius >= 0) || !std::isfinite(radius))
    throw Error(maze.source + ": geometry radius must be finite and >= 0, got " +
                std::to_string(radius));
  auto scene = std::make_unique<FclScene>("map", maze.bounds(), radius);
  // walls are tall enough that the z = 0 query shapes always meet them
  const double h = 2 * std::max(1.0, radius) + 2;
  for (const Rect& w : maze.wall_rects()) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = Eigen::Vector3d(0.5 * (w.x_min + w.x_max), 0.5 * (w.y_min + w.y_max), 0);
    scene->add(std::make_shared<fcl::Boxd>(w.x_max - w.x_min, w.y_max - w.y_min, h), tf);
  }
  scene->finish();
  return scene;
}

OccupancyGrid occupancy_grid(const double* points, int n, int dim, const Rect& bounds,
                             const OccupancySettings& s) {
  const std::string where = "occupancy geometry: ";
  if (!(s.resolution > 0) || !std::isfinite(s.resolution))
    throw Error(where + "resolution must be > 0");
  if (!(s.radius >= 0) || !std::isfinite(s.radius)) throw Error(where + "radius must be >= 0");
  if (s.dilate < 0) throw Error(where + "dilate must be >= 0");
  if (n < 1 || dim < 2) throw Error(where + "needs at least one visited point with x and y");
  if (!(bounds.x_max > bounds.x_min) || !(bounds.y_max > bounds.y_min))
    throw Error(where + "bounds are empty");
  OccupancyGrid g;
  g.bounds = bounds;
  g.resolution = s.resolution;
  const double res = s.resolution;
  const double nx = std::ceil((bounds.x_max - bounds.x_min) / res);
  const double ny = std::ceil((bounds.y_max - bounds.y_min) / res);
  if (nx * ny > 4'000'000)
    throw Error(where + "bounds / resolution give over 4M cells; raise the resolution");
  g.nx = static_cast<int>(nx);
  g.ny = static_cast<int>(ny);
  g.visited.assign(static_cast<size_t>(g.nx) * g.ny, 0);
  for (int i = 0; i < n; ++i) {
    const double x = points[static_cast<size_t>(i) * dim],
                 y = points[static_cast<size_t>(i) * dim + 1];
    if (!std::isfinite(x) || !std::isfinite(y)) throw Error(where + "non-finite visited point");
    const int cx = static_cast<int>(std::floor((x - bounds.x_min) / res));
    const int cy = static_cast<int>(std::floor((y - bounds.y_min) / res));
    for (int ddx = -s.dilate; ddx <= s.dilate; ++ddx)
      for (int ddy = -s.dilate; ddy <= s.dilate; ++ddy) {
        const int gx = cx + ddx, gy = cy + ddy;
        if (gx >= 0 && gx < g.nx && gy >= 0 && gy < g.ny)
          g.visited[static_cast<size_t>(gy) * g.nx + gx] = 1;
      }
  }
  return g;
}

std::unique_ptr<Geometry> occupancy_geometry(const OccupancyGrid& g, const OccupancySettings& s) {
  if (!(s.radius >= 0) || !std::isfinite(s.radius))
    throw Error("occupancy geometry: radius must be >= 0");
  if (g.nx < 1 || g.ny < 1 || g.visited.size() != static_cast<size_t>(g.nx) * g.ny)
    throw Error("occupancy geometry: the grid is empty or its cells do not match nx * ny");
  auto tree = std::make_shared<octomap::OcTree>(g.resolution);
  for (int gy = 0; gy < g.ny; ++gy)
    for (int gx = 0; gx < g.nx; ++gx) {
      const octomap::point3d c(static_cast<float>(g.bounds.x_min + (gx + 0.5) * g.resolution),
                               static_cast<float>(g.bounds.y_min + (gy + 0.5) * g.resolution),
                               0.0f);
      tree->updateNode(c, g.visited[static_cast<size_t>(gy) * g.nx + gx] == 0);
    }
  tree->updateInnerOccupancy();
  auto scene = std::make_unique<FclScene>("octomap", g.bounds, s.radius);
  scene->add(std::make_shared<fcl::OcTreed>(tree), fcl::Transform3d::Identity());
  scene->finish();
  return scene;
}

std::unique_ptr<Geometry> occupancy_geometry(const double* points, int n, int dim,
                                             const Rect& bounds, const OccupancySettings& s) {
  return occupancy_geometry(occupancy_grid(points, n, dim, bounds, s), s);
}

std::string OccupancyGrid::to_json() const {
  nlohmann::json rows = nlohmann::json::array();
  for (int gy = 0; gy < ny; ++gy) {
    std::string row(static_cast<size_t>(nx), '0');
    for (int gx = 0; gx < nx; ++gx)
      if (visited[static_cast<size_t>(gy) * nx + gx]) row[gx] = '1';
    rows.push_back(row);
  }
  nlohmann::json j = {{"bounds", {bounds.x_min, bounds.y_min, bounds.x_max, bounds.y_max}},
                      {"resolution", resolution},
                      {"nx", nx},
                      {"ny", ny},
                      {"rows", rows}};
  return j.dump();
}

OccupancyGrid OccupancyGrid::from_json(const std::string& text, const std::string& where) {
  OccupancyGrid g;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    const auto b = j.at("bounds").get<std::vector<double>>();
    if (b.size() != 4) throw Error(where + ": occupancy grid bounds need 4 numbers");
    g.bounds = {b[0], b[1], b[2], b[3]};
    g.resolution = j.at("resolution");
    g.nx = j.at("nx");
    g.ny = j.at("ny");
    const auto rows = j.at("rows").get<std::vector<std::string>>();
    if (g.nx < 1 || g.ny < 1 || rows.size() != static_cast<size_t>(g.ny) || !(g.resolution > 0))
      throw Error(where + ": occupancy grid has " + std::to_string(rows.size()) +
                  " rows for ny = " + std::to_string(g.ny) + " (or an empty size)");
    g.visited.assign(static_cast<size_t>(g.nx) * g.ny, 0);
    for (int gy = 0; gy < g.ny; ++gy) {
      if (rows[gy].size() != static_cast<size_t>(g.nx))
        throw Error(where + ": occupancy grid row " + std::to_string(gy) + " is not nx long");
      for (int gx = 0; gx < g.nx; ++gx)
        g.visited[static_cast<size_t>(gy) * g.nx + gx] = rows[gy][gx] == '1';
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": occupancy grid is corrupted (" + std::string(e.what()) + ")");
  }
  return g;
}

}  // namespace dgrl
