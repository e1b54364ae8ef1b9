#pragma once
// MazeSpec: one plain-data maze description, read from a YAML file under configs/mazes/.
// The env generates its MJCF from it and the planner builds its geometry from the same spec.
//
// File format (all lengths in metres):
//   name: pointmaze-u          # free text, defaults to the file's stem
//   cell_size: 4.0             # side of one grid cell, > 0
//   wall_height: 1.0           # optional, > 0, default 1
//   grid: |                    # rows of equal length; row 0 is the lowest y
//     #####                    #   '#' wall   '.' free   'S' start cell (exactly one)
//     #S..#                    #   'G' goal cell (zero or more; all free)
//     ###.#
//     #G..#
//     #####
//   origin_cell: [1, 1]        # optional [row, col] whose centre is the world origin; default S
//   extra_walls:               # optional axis-aligned boxes [x_min, y_min, x_max, y_max]
//     - [1.0, 1.0, 2.0, 3.0]
//
// World coordinates follow HRAC's maze_env: the centre of cell (row i, col j) is
// (j * S - x_o, i * S - y_o), where (x_o, y_o) = (col_o * S, row_o * S) of the origin cell.
//
// Orientation: the file's FIRST grid line is row 0, the LOWEST y (as in HRAC and OGBench, whose
// maze arrays index increasing y), so the text reads upside down compared with a plot whose y
// axis points up. `grid` may also be a YAML list of strings, one per row. Trailing blanks on a
// grid line are ignored; any other character than # . S G is an error. Errors about rows say
// "grid line N", counting from 1 (= row N - 1). Reachability (parse-time check and reachable())
// is on the cell grid only; extra_walls are not considered there.
#include <array>
#include <string>
#include <vector>

namespace dgrl {

struct Rect {
  double x_min = 0, y_min = 0, x_max = 0, y_max = 0;
};

struct MazeSpec {
  std::string name;
  std::string source;  // file the spec was read from ("<string>" when parsed inline)
  double cell_size = 1.0;
  double wall_height = 1.0;
  std::vector<std::string> grid;          // grid[i][j]: row i (i = 0 is the lowest y), column j
  std::array<int, 2> start_cell{{0, 0}};  // [row, col]
  std::vector<std::array<int, 2>> goal_cells;  // [row, col]
  std::array<int, 2> origin_cell{{0, 0}};      // [row, col]
  std::vector<Rect> extra_walls;

  int rows() const { return static_cast<int>(grid.size()); }
  int cols() const { return grid.empty() ? 0 : static_cast<int>(grid[0].size()); }
  bool is_wall_cell(int row, int col) const;  // out-of-grid counts as wall
  // world coordinates of a cell's centre
  std::array<double, 2> cell_center(int row, int col) const;
  // cell containing a world point (may be outside the grid)
  std::array<int, 2> cell_of(double x, double y) const;
  // axis-aligned world bounds of the whole grid
  Rect bounds() const;
  // every wall as a world rectangle: one per wall cell, then the extra walls
  std::vector<Rect> wall_rects() const;
  // free cells as [row, col]
  std::vector<std::array<int, 2>> free_cells() const;
  // true if the disc of radius r at (x, y) overlaps no wall
  bool point_free(double x, double y, double radius = 0.0) const;
  // true if goal cell g is reachable from the start cell through free cells (4-connected)
  bool reachable(const std::array<int, 2>& from, const std::array<int, 2>& to) const;
};

// Parse and validate; throws dgrl::Error naming the source, the field/line and the fix.
MazeSpec parse_maze(const std::string& yaml_text, const std::string& source = "<string>");
MazeSpec load_maze(const std::string& path);

}  // namespace dgrl
