#include "core/maze_spec.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace dgrl {
namespace {

const char* const kU =
    "name: u\n"
    "cell_size: 4.0\n"
    "grid: |\n"
    "  #####\n"
    "  #S..#\n"
    "  ###.#\n"
    "  #G..#\n"
    "  #####\n";

// The message of the dgrl::Error that parsing `text` throws ("" if it does not throw).
std::string parse_error(const std::string& text, const std::string& source = "m.yaml") {
  try {
    parse_maze(text, source);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// A maze file with the given grid block (already indented) and optional extra lines.
std::string with_grid(const std::string& rows, const std::string& extra = "") {
  return "cell_size: 2\ngrid: |\n" + rows + extra;
}

TEST(MazeSpec, ParsesUMaze) {
  MazeSpec m = parse_maze(kU);
  EXPECT_EQ(m.name, "u");
  EXPECT_EQ(m.source, "<string>");
  EXPECT_EQ(m.cell_size, 4.0);
  EXPECT_EQ(m.wall_height, 1.0);
  ASSERT_EQ(m.rows(), 5);
  EXPECT_EQ(m.cols(), 5);
  EXPECT_EQ(m.grid[1], "#S..#");  // first file line is row 0
  EXPECT_EQ(m.start_cell, (std::array<int, 2>{{1, 1}}));
  ASSERT_EQ(m.goal_cells.size(), 1u);
  EXPECT_EQ(m.goal_cells[0], (std::array<int, 2>{{3, 1}}));
  EXPECT_EQ(m.origin_cell, m.start_cell);  // default origin: the S cell
  EXPECT_TRUE(m.extra_walls.empty());
}

TEST(MazeSpec, ParsesOptionalFieldsAndListGrid) {
  MazeSpec m = parse_maze(
      "cell_size: 1\nwall_height: 0.5\ngrid: ['###', '#S#', '#.#', '###']\n"
      "origin_cell: [2, 1]\nextra_walls:\n  - [0.1, 0.2, 0.3, 0.4]\n",
      "dir/my-maze.yaml");
  EXPECT_EQ(m.name, "my-maze");  // defaults to the file stem
  EXPECT_EQ(m.wall_height, 0.5);
  EXPECT_EQ(m.rows(), 4);
  EXPECT_EQ(m.origin_cell, (std::array<int, 2>{{2, 1}}));
  ASSERT_EQ(m.extra_walls.size(), 1u);
  EXPECT_EQ(m.extra_walls[0].x_min, 0.1);
  EXPECT_EQ(m.extra_walls[0].y_max, 0.4);
  auto walls = m.wall_rects();
  EXPECT_EQ(walls.size(), 11u);  // 10 wall cells, then the extra wall
  EXPECT_EQ(walls.back().x_max, 0.3);
}

TEST(MazeSpec, TrailingBlanksAreNotCells) {
  MazeSpec m = parse_maze("cell_size: 1\ngrid: \"###  \\n#S#\\r\\n###\\n\\n\"\n");
  EXPECT_EQ(m.rows(), 3);
  EXPECT_EQ(m.cols(), 3);
}

TEST(MazeSpec, Geometry) {
  MazeSpec m = parse_maze(kU);
  auto c = m.cell_center(1, 1);
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 0.0);
  c = m.cell_center(3, 1);
  EXPECT_EQ(c[0], 0.0);
  EXPECT_EQ(c[1], 8.0);
  c = m.cell_center(1, 3);
  EXPECT_EQ(c[0], 8.0);
  EXPECT_EQ(c[1], 0.0);

  EXPECT_EQ(m.cell_of(0, 0), (std::array<int, 2>{{1, 1}}));
  EXPECT_EQ(m.cell_of(1.99, -1.99), (std::array<int, 2>{{1, 1}}));
  EXPECT_EQ(m.cell_of(2.01, 0), (std::array<int, 2>{{1, 2}}));
  EXPECT_EQ(m.cell_of(0, 8.5), (std::array<int, 2>{{3, 1}}));
  EXPECT_EQ(m.cell_of(-7, -7), (std::array<int, 2>{{-1, -1}}));  // outside the grid
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) {
      auto p = m.cell_center(i, j);
      EXPECT_EQ(m.cell_of(p[0], p[1]), (std::array<int, 2>{{i, j}}));
    }
  }

  Rect b = m.bounds();
  EXPECT_EQ(b.x_min, -6.0);
  EXPECT_EQ(b.y_min, -6.0);
  EXPECT_EQ(b.x_max, 14.0);
  EXPECT_EQ(b.y_max, 14.0);

  EXPECT_TRUE(m.is_wall_cell(0, 0));
  EXPECT_FALSE(m.is_wall_cell(1, 1));
  EXPECT_TRUE(m.is_wall_cell(-1, 1));  // out of grid counts as wall
  EXPECT_TRUE(m.is_wall_cell(1, 5));
  EXPECT_EQ(m.free_cells().size(), 7u);
  EXPECT_EQ(m.wall_rects().size(), 18u);
}

TEST(MazeSpec, PointFree) {
  MazeSpec m = parse_maze(kU);
  EXPECT_TRUE(m.point_free(0, 0));
  EXPECT_TRUE(m.point_free(0, 0, 1.9));
  EXPECT_FALSE(m.point_free(0, 0, 2.1));  // reaches the left wall face at x = -2
  EXPECT_FALSE(m.point_free(-2.0, 0));    // on the face counts as inside
  EXPECT_TRUE(m.point_free(-1.7, 0, 0.25));
  EXPECT_FALSE(m.point_free(-1.8, 0, 0.25));
  EXPECT_FALSE(m.point_free(0, 4));    // middle of the wall row
  EXPECT_TRUE(m.point_free(8, 4));     // the U's bend
  EXPECT_FALSE(m.point_free(-10, 0));  // outside the grid
  // corner of wall cell (2, 2) is at (6, 2): a disc near it but not touching is free
  EXPECT_TRUE(m.point_free(6.3, 1.7, 0.4));
  EXPECT_FALSE(m.point_free(6.1, 1.9, 0.2));
  MazeSpec e = parse_maze(std::string(kU) + "extra_walls:\n  - [3, -1, 5, 1]\n");
  EXPECT_FALSE(e.point_free(4, 0));
  EXPECT_FALSE(e.point_free(2.8, 0, 0.25));
  EXPECT_TRUE(e.point_free(2.7, 0, 0.25));
}

TEST(MazeSpec, Reachable) {
  MazeSpec m = parse_maze(kU);
  EXPECT_TRUE(m.reachable({{1, 1}}, {{3, 1}}));
  EXPECT_TRUE(m.reachable({{3, 1}}, {{1, 1}}));
  EXPECT_FALSE(m.reachable({{1, 1}}, {{2, 1}}));  // a wall
  MazeSpec split = parse_maze(with_grid("  #####\n  #S#.#\n  #####\n"));
  EXPECT_FALSE(split.reachable({{1, 1}}, {{1, 3}}));
  EXPECT_TRUE(split.reachable({{1, 1}}, {{1, 1}}));
}

// Each error names the source and the field or grid line, and says how to fix it.
TEST(MazeSpec, RaggedRow) {
  std::string e = parse_error(with_grid("  #####\n  #S..#\n  ####\n"), "configs/mazes/x.yaml");
  EXPECT_EQ(e,
            "configs/mazes/x.yaml: grid line 3: row has 4 cells, expected 5 (all rows must have "
            "the same length)");
}

TEST(MazeSpec, UnknownSymbol) {
  std::string e = parse_error(with_grid("  ###\n  #Sx\n  ###\n"));
  EXPECT_NE(e.find("m.yaml: grid line 2, column 3: unknown cell symbol 'x'"), std::string::npos)
      << e;
  EXPECT_NE(e.find("'#' wall, '.' free, 'S' start, 'G' goal"), std::string::npos) << e;
}

TEST(MazeSpec, StartCellCount) {
  std::string e = parse_error(with_grid("  ###\n  #.#\n  ###\n"));
  EXPECT_NE(e.find("m.yaml: grid: no start cell 'S'"), std::string::npos) << e;
  e = parse_error(with_grid("  ####\n  #S.#\n  #.S#\n  ####\n"));
  EXPECT_NE(e.find("grid line 3: second start cell 'S' at (2, 2), first at (1, 1)"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("exactly one 'S'"), std::string::npos) << e;
}

TEST(MazeSpec, CellSize) {
  std::string e = parse_error("grid: |\n  #S#\n");
  EXPECT_NE(e.find("m.yaml: missing required key 'cell_size'"), std::string::npos) << e;
  e = parse_error("cell_size: 0\ngrid: |\n  #S#\n");
  EXPECT_NE(e.find("m.yaml: cell_size (line 1): must be > 0, got 0"), std::string::npos) << e;
  e = parse_error("cell_size: -2\ngrid: |\n  #S#\n");
  EXPECT_NE(e.find("cell_size (line 1): must be > 0"), std::string::npos) << e;
  e = parse_error("cell_size: big\ngrid: |\n  #S#\n");
  EXPECT_NE(e.find("cell_size (line 1): expected a number, got 'big'"), std::string::npos) << e;
  e = parse_error("cell_size: 1\nwall_height: 0\ngrid: |\n  #S#\n");
  EXPECT_NE(e.find("wall_height (line 2): must be > 0"), std::string::npos) << e;
}

TEST(MazeSpec, UnknownKey) {
  std::string e = parse_error(with_grid("  #S#\n", "cellsize: 3\n"));
  EXPECT_NE(e.find("m.yaml: unknown key 'cellsize' (line 4)"), std::string::npos) << e;
  EXPECT_NE(e.find("valid: name, cell_size, wall_height, grid, origin_cell, extra_walls"),
            std::string::npos)
      << e;
}

TEST(MazeSpec, EmptyGrid) {
  std::string e = parse_error("cell_size: 1\ngrid: \"\"\n");
  EXPECT_NE(e.find("m.yaml: grid: empty"), std::string::npos) << e;
  e = parse_error("cell_size: 1\ngrid:\n");
  EXPECT_NE(e.find("m.yaml: grid: empty"), std::string::npos) << e;
  e = parse_error("cell_size: 1\n");
  EXPECT_NE(e.find("m.yaml: missing required key 'grid'"), std::string::npos) << e;
  e = parse_error("");
  EXPECT_NE(e.find("m.yaml: empty maze file"), std::string::npos) << e;
}

TEST(MazeSpec, UnreachableGoal) {
  std::string e = parse_error(with_grid("  #####\n  #S#G#\n  #####\n"));
  EXPECT_NE(e.find("m.yaml: grid: unreachable goal cell (1, 3) from start cell (1, 1)"),
            std::string::npos)
      << e;
}

TEST(MazeSpec, OriginCell) {
  const std::string g = "  ####\n  #S.#\n  ####\n";
  std::string e = parse_error(with_grid(g, "origin_cell: [5, 1]\n"));
  EXPECT_NE(e.find("m.yaml: origin_cell (line 6): (5, 1) is outside the 3x4 grid"),
            std::string::npos)
      << e;
  e = parse_error(with_grid(g, "origin_cell: [1, -1]\n"));
  EXPECT_NE(e.find("origin_cell (line 6): (1, -1) is outside"), std::string::npos) << e;
  e = parse_error(with_grid(g, "origin_cell: [0, 0]\n"));
  EXPECT_NE(e.find("origin_cell (line 6): (0, 0) is a wall (pick a free cell)"), std::string::npos)
      << e;
  e = parse_error(with_grid(g, "origin_cell: [1]\n"));
  EXPECT_NE(e.find("origin_cell (line 6): expected [row, col]"), std::string::npos) << e;
  e = parse_error(with_grid(g, "origin_cell: [1, 1.5]\n"));
  EXPECT_NE(e.find("origin_cell[1] (line 6): expected an integer, got '1.5'"), std::string::npos)
      << e;
  MazeSpec m = parse_maze(with_grid(g, "origin_cell: [1, 2]\n"));
  EXPECT_EQ(m.cell_center(1, 2)[0], 0.0);
  EXPECT_EQ(m.cell_center(1, 1)[0], -2.0);
}

TEST(MazeSpec, ExtraWalls) {
  const std::string g = "  ###\n  #S#\n  ###\n";
  std::string e = parse_error(with_grid(g, "extra_walls:\n  - [0, 0, 1, 1]\n  - [0, 0, 1]\n"));
  EXPECT_NE(e.find("m.yaml: extra_walls[1] (line 8): expected 4 numbers [x_min, y_min, x_max, "
                   "y_max], got 3 values"),
            std::string::npos)
      << e;
  e = parse_error(with_grid(g, "extra_walls:\n  - [1, 0, 1, 1]\n"));
  EXPECT_NE(e.find("extra_walls[0] (line 7): needs x_min < x_max and y_min < y_max"),
            std::string::npos)
      << e;
  e = parse_error(with_grid(g, "extra_walls:\n  - [0, 2, 1, 1]\n"));
  EXPECT_NE(e.find("extra_walls[0] (line 7): needs x_min < x_max"), std::string::npos) << e;
  e = parse_error(with_grid(g, "extra_walls:\n  - [0, a, 1, 1]\n"));
  EXPECT_NE(e.find("extra_walls[0] (line 7): expected a number, got 'a'"), std::string::npos) << e;
  e = parse_error(with_grid(g, "extra_walls: 3\n"));
  EXPECT_NE(e.find("extra_walls (line 6): expected a list"), std::string::npos) << e;
}

TEST(MazeSpec, YamlSyntaxError) {
  std::string e = parse_error("cell_size: 1\ngrid: [\"#S#\"\nname: x\n");
  EXPECT_NE(e.find("m.yaml: line "), std::string::npos) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
  e = parse_error("- 1\n- 2\n");
  EXPECT_NE(e.find("m.yaml: expected a map at the top level"), std::string::npos) << e;
}

TEST(MazeSpec, LoadMissingFileNamesPath) {
  try {
    load_maze("/nonexistent/maze.yaml");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/maze.yaml"), std::string::npos);
  }
}

TEST(MazeSpec, ShippedUMaze) {
  MazeSpec m = load_maze(std::string(DGRL_SOURCE_DIR) + "/configs/mazes/pointmaze-u.yaml");
  EXPECT_EQ(m.name, "pointmaze-u");
  EXPECT_EQ(m.rows(), 5);
  EXPECT_EQ(m.cols(), 5);
  EXPECT_EQ(m.cell_size, 4.0);
  auto s = m.cell_center(m.start_cell[0], m.start_cell[1]);
  EXPECT_EQ(s, (std::array<double, 2>{{0.0, 0.0}}));
  ASSERT_EQ(m.goal_cells.size(), 1u);
  auto g = m.cell_center(m.goal_cells[0][0], m.goal_cells[0][1]);
  EXPECT_EQ(g, (std::array<double, 2>{{0.0, 8.0}}));
}

TEST(MazeSpec, ShippedLargeMaze) {
  MazeSpec m = load_maze(std::string(DGRL_SOURCE_DIR) + "/configs/mazes/pointmaze-large.yaml");
  EXPECT_EQ(m.name, "pointmaze-large");
  EXPECT_EQ(m.rows(), 9);
  EXPECT_EQ(m.cols(), 12);
  EXPECT_EQ(m.start_cell, (std::array<int, 2>{{1, 1}}));
  EXPECT_EQ(m.origin_cell, (std::array<int, 2>{{1, 1}}));
  // OGBench's ij_to_xy: (4j - 4, 4i - 4)
  EXPECT_EQ(m.cell_center(7, 10), (std::array<double, 2>{{36.0, 24.0}}));
  EXPECT_EQ(m.cell_center(0, 0), (std::array<double, 2>{{-4.0, -4.0}}));
  // OGBench's maze_map rows, row 0 first
  const char* ogbench[9] = {"############", "#....#.....#", "#.##.#.#.#.#",
                            "#......#...#", "#.####.###.#", "#..#.#.....#",
                            "##.#.#.#.###", "#..#...#...#", "############"};
  for (int i = 0; i < 9; ++i)
    for (int j = 0; j < 12; ++j)
      EXPECT_EQ(m.is_wall_cell(i, j), ogbench[i][j] == '#') << "cell " << i << "," << j;
  EXPECT_EQ(m.goal_cells.size(), 4u);
  for (const auto& g : m.goal_cells) EXPECT_TRUE(m.reachable(m.start_cell, g));
}

}  // namespace
}  // namespace dgrl

namespace dgrl {
namespace {

// Inputs the fuzzer (bench/fuzz) found: each once escaped as a yaml-cpp exception or as a
// message with a raw line break.
TEST(MazeSpec, FuzzFindingsAreOneLineErrors) {
  const std::string cases[] = {
      "cell_size: 4\n? - a\n: 1\n",  // a sequence used as a key
      "grid: \"#S\\\x01#\"\n",       // a YAML escape of a control character
      "grid: \"\\\n\"\n",            // a YAML escape of a line break
  };
  for (const std::string& text : cases) {
    try {
      parse_maze(text, "m.yaml");
      ADD_FAILURE() << "no error for " << text;
    } catch (const Error& e) {
      std::string m = e.what();
      EXPECT_EQ(m.rfind("m.yaml: ", 0), 0u) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
}

}  // namespace
}  // namespace dgrl
