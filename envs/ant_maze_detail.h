#pragma once
// What ant_maze.cpp (the env) and ant_maze_mjcf.cpp (its MJCF and protocol text) share: how
// numbers, cells, rectangles and goal boxes are written in messages and protocol strings, and
// the world rectangle of a rectangle of cells. Private to envs/.
#include <array>
#include <sstream>
#include <string>

#include "core/maze_spec.h"
#include "envs/ant_maze.h"
#include "envs/mujoco_util.h"

namespace dgrl::ant_maze_detail {

inline std::string num(double v) { return mj_num(v); }

// Numbers in messages and protocol strings: 6 significant digits, so that 3.5 * 3.2 prints as
// 11.2, not as its exact double.
inline std::string txt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

inline std::string cell_str(const std::array<int, 2>& c) {
  return "(" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ")";
}

inline std::string vec_str(const Vec& v) {
  std::string s = "(";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + txt(v[i]);
  return s + ")";
}

// "(x, y)" for a point box, "[x0, x1]x[y0, y1]" otherwise.
inline std::string rect_str(const Rect& r) {
  if (r.x_min == r.x_max && r.y_min == r.y_max) return vec_str({r.x_min, r.y_min});
  return "[" + txt(r.x_min) + ", " + txt(r.x_max) + "]x[" + txt(r.y_min) + ", " + txt(r.y_max) +
         "]";
}

inline std::string goal_str(const Vec& lo, const Vec& hi) {
  if (lo == hi) return vec_str(lo);
  std::string s;
  for (size_t i = 0; i < lo.size(); ++i)
    s += (i ? "x[" : "[") + txt(lo[i]) + ", " + txt(hi[i]) + "]";
  return s;
}

inline bool is_zero(const Rect& r) {
  return r.x_min == 0 && r.y_min == 0 && r.x_max == 0 && r.y_max == 0;
}

// World rectangle of a cell rectangle.
inline Rect cell_rect(const MazeSpec& maze, const std::array<int, 4>& c) {
  const double h = 0.5 * maze.cell_size;
  auto lo = maze.cell_center(c[0], c[1]);
  auto hi = maze.cell_center(c[2], c[3]);
  return {lo[0] - h, lo[1] - h, hi[0] + h, hi[1] + h};
}

}  // namespace dgrl::ant_maze_detail
