#include "core/maze_spec.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <iterator>
#include <sstream>

#include "core/error.h"
#include "core/fs.h"

namespace dgrl {
namespace {

const char* const kValidKeys = "name, cell_size, wall_height, grid, origin_cell, extra_walls";
const char* const kValidCells = "'#' wall, '.' free, 'S' start, 'G' goal";

std::string cell_str(int row, int col) {
  return "(" + std::to_string(row) + ", " + std::to_string(col) + ")";
}

// "line N" of the YAML file for a node, so that errors point at the text the user wrote.
std::string at_line(const YAML::Node& node) {
  int line = node.Mark().line;
  return line >= 0 ? " (line " + std::to_string(line + 1) + ")" : "";
}

// The file's stem ("configs/mazes/u.yaml" -> "u"); the default maze name.
std::string stem_of(const std::string& source) {
  if (source.empty() || source.front() == '<') return "maze";
  size_t slash = source.find_last_of('/');
  std::string base = slash == std::string::npos ? source : source.substr(slash + 1);
  size_t dot = base.find_last_of('.');
  if (dot != std::string::npos && dot > 0) base = base.substr(0, dot);
  return base.empty() ? "maze" : base;
}

class Parser {
 public:
  explicit Parser(const std::string& source) : src_(source) {}

  [[noreturn]] void fail(const std::string& msg) const { throw Error(src_ + ": " + msg); }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsScalar()) fail(field + at_line(node) + ": expected a number");
    double v = 0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(field + at_line(node) + ": expected a number, got '" + node.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(field + at_line(node) + ": must be finite, got " + node.Scalar());
    return v;
  }

  int integer(const YAML::Node& node, const std::string& field) const {
    int v = 0;
    bool ok = node.IsScalar();
    if (ok) {
      try {
        v = node.as<int>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      fail(field + at_line(node) + ": expected an integer, got '" +
           (node.IsScalar() ? node.Scalar() : std::string("a non-scalar")) + "'");
    }
    return v;
  }

  double positive(const YAML::Node& node, const std::string& field) const {
    double v = number(node, field);
    if (v <= 0) fail(field + at_line(node) + ": must be > 0, got " + node.Scalar());
    return v;
  }

  // Grid rows from either a block string ("grid: |") or a list of strings.
  std::vector<std::string> grid_lines(const YAML::Node& node) const {
    std::vector<std::string> lines;
    if (node.IsScalar()) {
      std::istringstream is(node.Scalar());
      std::string line;
      while (std::getline(is, line)) {
        // trailing blanks and CR are invisible in an editor, so they are not cells
        while (!line.empty() && (line.back() == ' ' || line.back() == '\t' || line.back() == '\r'))
          line.pop_back();
        lines.push_back(line);
      }
      // a block scalar may end in blank lines ("|+"); they are not rows
      while (!lines.empty() && lines.back().empty()) lines.pop_back();
    } else if (node.IsSequence()) {
      for (size_t i = 0; i < node.size(); ++i) {
        if (!node[i].IsScalar())
          fail("grid line " + std::to_string(i + 1) + at_line(node[i]) + ": expected a string");
        lines.push_back(node[i].Scalar());
      }
    } else if (!node.IsNull()) {
      fail("grid" + at_line(node) + ": expected a block string (grid: |) or a list of strings");
    }
    return lines;
  }

  std::array<int, 2> cell_pair(const YAML::Node& node, const std::string& field) const {
    if (!node.IsSequence() || node.size() != 2)
      fail(field + at_line(node) + ": expected [row, col]");
    return {{integer(node[0], field + "[0]"), integer(node[1], field + "[1]")}};
  }

 private:
  std::string src_;
};

}  // namespace

bool MazeSpec::is_wall_cell(int row, int col) const {
  if (row < 0 || row >= rows() || col < 0 || col >= cols()) return true;
  return grid[static_cast<size_t>(row)][static_cast<size_t>(col)] == '#';
}

std::array<double, 2> MazeSpec::cell_center(int row, int col) const {
  return {{(col - origin_cell[1]) * cell_size, (row - origin_cell[0]) * cell_size}};
}

std::array<int, 2> MazeSpec::cell_of(double x, double y) const {
  // cell (i, j) covers [centre - S/2, centre + S/2); shift by half a cell, then floor
  int col = static_cast<int>(std::floor(x / cell_size + origin_cell[1] + 0.5));
  int row = static_cast<int>(std::floor(y / cell_size + origin_cell[0] + 0.5));
  return {{row, col}};
}

Rect MazeSpec::bounds() const {
  Rect r;
  r.x_min = (-0.5 - origin_cell[1]) * cell_size;
  r.y_min = (-0.5 - origin_cell[0]) * cell_size;
  r.x_max = (cols() - 0.5 - origin_cell[1]) * cell_size;
  r.y_max = (rows() - 0.5 - origin_cell[0]) * cell_size;
  return r;
}

std::vector<Rect> MazeSpec::wall_rects() const {
  std::vector<Rect> out;
  const double h = 0.5 * cell_size;
  for (int i = 0; i < rows(); ++i) {
    for (int j = 0; j < cols(); ++j) {
      if (!is_wall_cell(i, j)) continue;
      auto c = cell_center(i, j);
      out.push_back({c[0] - h, c[1] - h, c[0] + h, c[1] + h});
    }
  }
  out.insert(out.end(), extra_walls.begin(), extra_walls.end());
  return out;
}

std::vector<std::array<int, 2>> MazeSpec::free_cells() const {
  std::vector<std::array<int, 2>> out;
  for (int i = 0; i < rows(); ++i)
    for (int j = 0; j < cols(); ++j)
      if (!is_wall_cell(i, j)) out.push_back({{i, j}});
  return out;
}

namespace {

// Overlap of a closed disc with a closed rectangle; with radius 0 a point on the face counts as
// inside, so a "free" point is never on a wall.
bool disc_hits(const Rect& r, double x, double y, double radius) {
  double dx = std::max({r.x_min - x, 0.0, x - r.x_max});
  double dy = std::max({r.y_min - y, 0.0, y - r.y_max});
  double d2 = dx * dx + dy * dy;
  return d2 == 0.0 || d2 < radius * radius;
}

}  // namespace

bool MazeSpec::point_free(double x, double y, double radius) const {
  // Only the cells the disc's bounding box touches can hit it, widened by one cell because cells
  // are closed rectangles: a point exactly on a face also touches the neighbour. Cells outside
  // the grid count as walls, so a point that leaves the maze is never free.
  auto lo = cell_of(x - radius, y - radius);
  auto hi = cell_of(x + radius, y + radius);
  const double h = 0.5 * cell_size;
  for (int i = lo[0] - 1; i <= hi[0] + 1; ++i) {
    for (int j = lo[1] - 1; j <= hi[1] + 1; ++j) {
      if (!is_wall_cell(i, j)) continue;
      auto c = cell_center(i, j);
      if (disc_hits({c[0] - h, c[1] - h, c[0] + h, c[1] + h}, x, y, radius)) return false;
    }
  }
  for (const Rect& r : extra_walls)
    if (disc_hits(r, x, y, radius)) return false;
  return true;
}

bool MazeSpec::reachable(const std::array<int, 2>& from, const std::array<int, 2>& to) const {
  if (is_wall_cell(from[0], from[1]) || is_wall_cell(to[0], to[1])) return false;
  std::vector<char> seen(static_cast<size_t>(rows() * cols()), 0);
  auto idx = [&](int i, int j) { return static_cast<size_t>(i * cols() + j); };
  std::deque<std::array<int, 2>> queue{from};
  seen[idx(from[0], from[1])] = 1;
  const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
  while (!queue.empty()) {
    auto c = queue.front();
    queue.pop_front();
    if (c == to) return true;
    for (int k = 0; k < 4; ++k) {
      int i = c[0] + di[k], j = c[1] + dj[k];
      if (is_wall_cell(i, j) || seen[idx(i, j)]) continue;
      seen[idx(i, j)] = 1;
      queue.push_back({{i, j}});
    }
  }
  return false;
}

namespace {
MazeSpec parse_maze_checked(const std::string& yaml_text, const std::string& source);
}

MazeSpec parse_maze(const std::string& yaml_text, const std::string& source) {
  try {
    return parse_maze_checked(yaml_text, source);
  } catch (const YAML::Exception& e) {
    // a node shape the checks below did not foresee; still one line naming the place
    throw Error(source + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg +
                " (see the format in core/maze_spec.h)");
  }
}

namespace {
MazeSpec parse_maze_checked(const std::string& yaml_text, const std::string& source) {
  Parser p(source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    p.fail("line " + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg +
           " (fix the file's YAML syntax)");
  }
  const std::string keys = kValidKeys;
  if (root.IsNull()) p.fail("empty maze file (expected a map with keys " + keys + ")");
  if (!root.IsMap()) p.fail("expected a map at the top level with keys " + keys);

  for (const auto& kv : root) {
    if (!kv.first.IsScalar()) p.fail("keys must be plain names" + at_line(kv.first));
    std::string key = kv.first.as<std::string>();
    const char* const known[] = {"name",        "grid",        "cell_size",
                                 "wall_height", "origin_cell", "extra_walls"};
    if (std::find(std::begin(known), std::end(known), key) == std::end(known))
      p.fail("unknown key '" + key + "'" + at_line(kv.first) + " (valid: " + keys + ")");
  }

  MazeSpec m;
  m.source = source;
  m.name = stem_of(source);
  if (root["name"]) {
    if (!root["name"].IsScalar()) p.fail("name" + at_line(root["name"]) + ": expected a string");
    m.name = root["name"].Scalar();
  }
  if (!root["cell_size"])
    p.fail("missing required key 'cell_size' (the side of one grid cell in metres, e.g. 4.0)");
  m.cell_size = p.positive(root["cell_size"], "cell_size");
  if (root["wall_height"]) m.wall_height = p.positive(root["wall_height"], "wall_height");

  if (!root["grid"])
    p.fail("missing required key 'grid' (rows of " + std::string(kValidCells) + ")");
  m.grid = p.grid_lines(root["grid"]);
  if (m.grid.empty() || m.grid[0].empty())
    p.fail("grid: empty (give at least one row of cells: " + std::string(kValidCells) + ")");

  bool have_start = false;
  for (int i = 0; i < m.rows(); ++i) {
    const std::string& row = m.grid[static_cast<size_t>(i)];
    const std::string where = "grid line " + std::to_string(i + 1);
    if (static_cast<int>(row.size()) != m.cols()) {
      p.fail(where + ": row has " + std::to_string(row.size()) + " cells, expected " +
             std::to_string(m.cols()) + " (all rows must have the same length)");
    }
    for (int j = 0; j < m.cols(); ++j) {
      char c = row[static_cast<size_t>(j)];
      if (c == 'S') {
        if (have_start) {
          p.fail(where + ": second start cell 'S' at " + cell_str(i, j) + ", first at " +
                 cell_str(m.start_cell[0], m.start_cell[1]) + " (exactly one 'S' allowed)");
        }
        have_start = true;
        m.start_cell = {{i, j}};
      } else if (c == 'G') {
        m.goal_cells.push_back({{i, j}});
      } else if (c != '#' && c != '.') {
        p.fail(where + ", column " + std::to_string(j + 1) + ": unknown cell symbol '" +
               std::string(1, c) + "' (valid: " + kValidCells + ")");
      }
    }
  }
  if (!have_start) p.fail("grid: no start cell 'S' (mark exactly one free cell with 'S')");
  for (const auto& g : m.goal_cells) {
    if (!m.reachable(m.start_cell, g)) {
      p.fail("grid: unreachable goal cell " + cell_str(g[0], g[1]) + " from start cell " +
             cell_str(m.start_cell[0], m.start_cell[1]) +
             " (connect it through 4-connected free cells or remove the 'G')");
    }
  }

  m.origin_cell = m.start_cell;
  if (root["origin_cell"]) {
    const YAML::Node& n = root["origin_cell"];
    m.origin_cell = p.cell_pair(n, "origin_cell");
    int r = m.origin_cell[0], c = m.origin_cell[1];
    if (r < 0 || r >= m.rows() || c < 0 || c >= m.cols()) {
      p.fail("origin_cell" + at_line(n) + ": " + cell_str(r, c) + " is outside the " +
             std::to_string(m.rows()) + "x" + std::to_string(m.cols()) +
             " grid (use [row, col] with 0 <= row < " + std::to_string(m.rows()) + ", 0 <= col < " +
             std::to_string(m.cols()) + ")");
    }
    if (m.is_wall_cell(r, c))
      p.fail("origin_cell" + at_line(n) + ": " + cell_str(r, c) + " is a wall (pick a free cell)");
  }

  if (root["extra_walls"]) {
    const YAML::Node& n = root["extra_walls"];
    if (!n.IsSequence())
      p.fail("extra_walls" + at_line(n) + ": expected a list of [x_min, y_min, x_max, y_max]");
    for (size_t k = 0; k < n.size(); ++k) {
      const std::string f = "extra_walls[" + std::to_string(k) + "]";
      const YAML::Node& w = n[k];
      if (!w.IsSequence() || w.size() != 4) {
        p.fail(f + at_line(w) + ": expected 4 numbers [x_min, y_min, x_max, y_max], got " +
               (w.IsSequence() ? std::to_string(w.size()) + " values" : std::string("a non-list")));
      }
      Rect r{p.number(w[0], f), p.number(w[1], f), p.number(w[2], f), p.number(w[3], f)};
      if (r.x_min >= r.x_max || r.y_min >= r.y_max) {
        p.fail(f + at_line(w) + ": needs x_min < x_max and y_min < y_max " +
               "(order is [x_min, y_min, x_max, y_max])");
      }
      m.extra_walls.push_back(r);
    }
  }
  return m;
}

}  // namespace

MazeSpec load_maze(const std::string& path) { return parse_maze(read_file(path), path); }

}  // namespace dgrl
