#include "viz/graph_svg.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_util.h"

namespace dgrl {
namespace {

// U-maze in world coordinates: cell size 4, origin at the start cell
const char* const kU =
    "name: u\n"
    "cell_size: 4.0\n"
    "grid: |\n"
    "  #####\n"
    "  #S..#\n"
    "  ###.#\n"
    "  #G..#\n"
    "  #####\n";

// four nodes over two code groups; edges 0->1, 1->2, 2->3 (pruned), 1->0
GoalGraph maze_graph() {
  GoalGraph g(2);
  std::vector<std::vector<double>> pts = {{0, 0}, {4, 0}, {8, 4}, {0, 8}};
  g.add_node({0, 1}, pts[0].data());
  g.add_node({1, 1}, pts[1].data());
  g.add_node({2, 0}, pts[2].data());
  g.add_node({3, 0}, pts[3].data());
  for (int k = 0; k < 5; ++k) g.add_node({1, 1}, pts[1].data());
  g.add_edge_observation({0, 1}, {1, 1}, 2);
  g.add_edge_observation({1, 1}, {2, 0}, 3);
  g.add_edge_observation({2, 0}, {3, 0}, 4);
  g.add_edge_observation({1, 1}, {0, 1}, 2);
  g.prune_edge(g.find_edge(2, 3));
  return g;
}

TEST(GraphSvg, NodesEdgesAndWalls) {
  const GoalGraph g = maze_graph();
  const MazeSpec maze = parse_maze(kU);
  SvgOptions opt;
  opt.title = "U-maze <graph> & plan";
  const std::string svg = graph_to_svg(g, &maze, opt);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u) << svg;
  EXPECT_EQ(svg.substr(svg.size() - 7), "</svg>\n");
  EXPECT_EQ(count(svg, "<svg"), 1);

  const auto circles = elements(svg, "circle");
  EXPECT_EQ(static_cast<int>(circles.size()), g.num_nodes());
  EXPECT_EQ(count(svg, "<circle"), g.num_nodes());
  for (const auto& c : circles) EXPECT_NE(c.find("><title>node "), std::string::npos) << c;
  EXPECT_NE(svg.find("<title>node 1: code 1-1\nvisits 6\nprototype (4, 0)</title>"),
            std::string::npos)
      << svg;

  const auto lines = elements(svg, "line");
  EXPECT_EQ(lines.size(), 3u);  // usable edges only: the pruned 2 -> 3 is left out
  EXPECT_EQ(count(svg, "<line"), 3);
  for (const auto& l : lines) {
    EXPECT_NE(l.find("marker-end=\"url(#dgrl-arrow)\"><title>"), std::string::npos) << l;
  }
  EXPECT_NE(svg.find("<title>1-1 -&gt; 2-0\ncount 1, mean steps 3, min steps 3\ncost 3</title>"),
            std::string::npos)
      << svg;
  EXPECT_EQ(svg.find("2-0 -&gt; 3-0"), std::string::npos);

  EXPECT_EQ(count(svg, "<rect class=\"wall\""), static_cast<int>(maze.wall_rects().size()));
  EXPECT_EQ(count(svg, "<polyline"), 0);
  // caption escaped; legend lists the values of group 0
  EXPECT_NE(svg.find(">U-maze &lt;graph&gt; &amp; plan</text>"), std::string::npos);
  EXPECT_EQ(svg.find("<graph>"), std::string::npos);
  EXPECT_NE(svg.find("node colour: code group 0"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"legend-swatch\""), 4);
  EXPECT_NE(svg.find("4 nodes, 3 of 4 edges usable"), std::string::npos);
}

TEST(GraphSvg, ChasmsAndBlocksAreDrawnOverTheFloor) {
  const GoalGraph g = maze_graph();
  const MazeSpec maze = parse_maze(kU);
  SvgOptions opt;
  EXPECT_EQ(graph_to_svg(g, &maze, opt).find("class=\"chasm\""), std::string::npos);
  opt.features.chasms = {Rect{2, -2, 6, 2}};
  opt.features.blocks = {Rect{6, -2, 10, 2}, Rect{6, 6, 10, 10}};
  const std::string svg = graph_to_svg(g, &maze, opt);
  EXPECT_EQ(count(svg, "<rect class=\"chasm\""), 1);
  EXPECT_EQ(count(svg, "<rect class=\"block\""), 2);
  // the map's scale: the chasm (x from 2, 4 wide) and the first block (x from 6) are one width
  // apart
  const auto attr = [&](const std::string& cls, const std::string& name) {
    const size_t at = svg.find("<rect class=\"" + cls + "\"");
    const size_t v = svg.find(" " + name + "=\"", at) + name.size() + 3;
    return std::stod(svg.substr(v));
  };
  EXPECT_NEAR(attr("block", "x") - attr("chasm", "x"), attr("chasm", "width"), 0.02);
  EXPECT_NEAR(attr("block", "y"), attr("chasm", "y"), 0.02);
  EXPECT_NE(svg.find("<title>chasm (no floor)</title>"), std::string::npos) << svg;
  EXPECT_NE(svg.find("<title>movable block (start)</title>"), std::string::npos) << svg;
  // under the graph: every feature comes before the first node
  EXPECT_LT(svg.rfind("class=\"block\""), svg.find("<circle"));
}

TEST(GraphSvg, WorldYPointsUp) {
  // U-maze bounds: x, y in [-6, 14]; 800 px wide, margin 24: 37.6 px per unit, top at y = 14
  const MazeSpec maze = parse_maze(kU);
  GoalGraph g(2);
  std::vector<double> low = {0, 0}, high = {0, 8};
  g.add_node({0}, low.data());
  g.add_node({1}, high.data());
  const std::string svg = graph_to_svg(g, &maze);
  EXPECT_NE(svg.find("cx=\"249.6\" cy=\"550.4\""), std::string::npos) << svg;  // y = 0: lower
  EXPECT_NE(svg.find("cx=\"249.6\" cy=\"249.6\""), std::string::npos) << svg;  // y = 8: higher
}

TEST(GraphSvg, PlanStartGoalAndColourGroup) {
  const GoalGraph g = maze_graph();
  SvgOptions opt;
  opt.plan = {0, 1, 2};
  opt.start = std::array<double, 2>{0.5, 0.5};
  opt.goal = std::array<double, 2>{8, 4};
  opt.color_group = 1;
  const std::string svg = graph_to_svg(g, nullptr, opt);  // no maze: bounds from the nodes
  EXPECT_EQ(count(svg, "<rect class=\"wall\""), 0);
  ASSERT_EQ(count(svg, "<polyline class=\"plan\""), 1);
  EXPECT_NE(svg.find("<title>plan: 0-1 -&gt; 1-1 -&gt; 2-0</title>"), std::string::npos) << svg;
  const auto plan = elements(svg, "polyline")[0];
  EXPECT_EQ(count(plan.substr(0, plan.find(">")), ","), 3);  // three points
  EXPECT_EQ(count(svg, "<polygon class=\"start\""), 1);
  EXPECT_EQ(count(svg, "<polygon class=\"goal\""), 1);
  EXPECT_NE(svg.find("node colour: code group 1"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"legend-swatch\""), 2);  // group 1 takes values 0 and 1
  EXPECT_EQ(count(svg, "<circle"), g.num_nodes());      // markers are not circles

  // group-1 value 1 (nodes 0, 1) and 0 (nodes 2, 3) get the palette's second and first colours
  const auto circles = elements(svg, "circle");
  EXPECT_NE(circles[0].find("fill=\"#f28e2b\""), std::string::npos) << circles[0];
  EXPECT_NE(circles[2].find("fill=\"#4e79a7\""), std::string::npos) << circles[2];
}

TEST(GraphSvg, RadiusGrowsWithVisits) {
  const GoalGraph g = maze_graph();  // node 1 has 6 visits, the others 1
  SvgOptions opt;
  opt.min_node_radius = 2;
  opt.max_node_radius = 14;
  const auto circles = elements(graph_to_svg(g, nullptr, opt), "circle");
  EXPECT_NE(circles[1].find("r=\"14\""), std::string::npos) << circles[1];
  // 2 + 12 * sqrt(1 / 6) = 6.899
  EXPECT_NE(circles[0].find("r=\"6.9\""), std::string::npos) << circles[0];
}

TEST(GraphSvg, MaxEdgesDrawsTheMostObservedOnes) {
  GoalGraph g = maze_graph();
  // 1 -> 2 seen three times, 1 -> 0 twice, 0 -> 1 once; 2 -> 3 pruned
  for (int k = 0; k < 2; ++k) g.add_edge_observation({1, 1}, {2, 0}, 3);
  g.add_edge_observation({1, 1}, {0, 1}, 2);
  SvgOptions opt;
  opt.max_edges = 2;
  const std::string svg = graph_to_svg(g, nullptr, opt);
  EXPECT_EQ(count(svg, "<line"), 2);
  EXPECT_NE(svg.find("<title>1-1 -&gt; 2-0\ncount 3"), std::string::npos) << svg;
  EXPECT_NE(svg.find("<title>1-1 -&gt; 0-1\ncount 2"), std::string::npos) << svg;
  EXPECT_EQ(svg.find("<title>0-1 -&gt; 1-1"), std::string::npos) << svg;
  EXPECT_NE(svg.find("3 of 4 edges usable (the 2 most observed drawn)"), std::string::npos);
  // at or above the usable count, and 0, draw them all
  for (long long m : {0LL, 3LL}) {
    opt.max_edges = m;
    const std::string all = graph_to_svg(g, nullptr, opt);
    EXPECT_EQ(count(all, "<line"), 3);
    EXPECT_EQ(all.find("most observed drawn"), std::string::npos);
  }
  opt.max_edges = -1;
  EXPECT_NE(error_of([&] { graph_to_svg(g, nullptr, opt); }).find("max_edges must be >= 0"),
            std::string::npos);
}

TEST(GraphSvg, BadOptionsAreErrors) {
  const GoalGraph g = maze_graph();
  SvgOptions opt;
  opt.plan = {0, 4};
  const std::string e = error_of([&] { graph_to_svg(g, nullptr, opt); });
  EXPECT_NE(e.find("plan[1] = 4 is not a node index; the graph has 4 nodes"), std::string::npos)
      << e;
  opt.plan = {-1};
  EXPECT_NE(error_of([&] { graph_to_svg(g, nullptr, opt); }).find("plan[0] = -1"),
            std::string::npos);

  SvgOptions group;
  group.color_group = 2;
  EXPECT_NE(error_of([&] { graph_to_svg(g, nullptr, group); }).find("color_group 2"),
            std::string::npos);
  SvgOptions narrow;
  narrow.width = 40;
  EXPECT_NE(error_of([&] { graph_to_svg(g, nullptr, narrow); }).find("width"), std::string::npos);
  SvgOptions start;
  start.start = std::array<double, 2>{0, 1.0 / 0.0};
  EXPECT_NE(error_of([&] { graph_to_svg(g, nullptr, start); }).find("start"), std::string::npos);
}

// Code points of a caption line and its y, for every <text> of the caption group.
struct CaptionLine {
  std::string text, attrs;
  double y = 0;
};
std::vector<CaptionLine> caption_lines(const std::string& svg) {
  std::vector<CaptionLine> out;
  const std::string group = svg.substr(svg.find("<g class=\"caption\">"));
  for (size_t at = group.find("<text "); at != std::string::npos;
       at = group.find("<text ", at + 1)) {
    CaptionLine c;
    const size_t open_end = group.find('>', at);
    c.attrs = group.substr(at, open_end - at);
    const size_t close = group.find_first_of("<", open_end + 1);
    c.text = group.substr(open_end + 1, close - open_end - 1);
    const size_t y = c.attrs.find(" y=\"");
    c.y = std::stod(c.attrs.substr(y + 4));
    out.push_back(c);
  }
  return out;
}

size_t code_points(const std::string& s) {
  size_t n = 0;
  for (char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

TEST(GraphSvg, ALongTitleWrapsWithinThePictureWidth) {
  // a report's title: task, step, colour group and the traced episode
  const std::string title =
      "pointmaze-u at step 6000, colour: code group 0; eval episode 0: failure in 300 steps "
      "(first of 0 plans)";
  SvgOptions opt;
  opt.width = 600;
  opt.title = title;
  const GoalGraph g = maze_graph();
  const std::string svg = graph_to_svg(g, nullptr, opt);
  const std::vector<CaptionLine> lines = caption_lines(svg);
  std::string joined;
  int title_lines = 0;
  for (const CaptionLine& c : lines) {
    const bool bold = c.attrs.find("font-weight=\"bold\"") != std::string::npos;
    const double font = bold ? 14 : 11;
    // within the margins at 0.75 em (bold) or 0.65 em per character: wider than DejaVu Sans,
    // rsvg-convert's sans-serif, sets such text
    EXPECT_LE(code_points(c.text) * font * (bold ? 0.75 : 0.65), opt.width - 2.0 * opt.margin)
        << c.text;
    if (bold) joined += (title_lines++ ? " " : "") + c.text;
  }
  EXPECT_GE(title_lines, 2);
  EXPECT_EQ(joined, title);  // broken at spaces, nothing lost
  // every line inside the picture, one below the other
  const double height = std::stod(svg.substr(svg.find("height=\"") + 8));
  for (size_t i = 1; i < lines.size(); ++i) EXPECT_GT(lines[i].y, lines[i - 1].y);
  EXPECT_LT(lines.back().y, height);
  EXPECT_NE(lines.back().text.find("4 nodes, 3 of 4 edges usable"), std::string::npos);
}

TEST(GraphSvg, ATitleBeyondThreeLinesEndsInAnEllipsisWithTheWholeTextOnHover) {
  SvgOptions opt;
  opt.width = 300;
  for (int k = 0; k < 40; ++k) opt.title += "word" + std::to_string(k) + " ";
  opt.title += "a-very-long-run-directory-name-without-any-space-in-it-at-all";
  const std::string svg = graph_to_svg(maze_graph(), nullptr, opt);
  int bold = 0;
  for (const CaptionLine& c : caption_lines(svg)) {
    if (c.attrs.find("font-weight=\"bold\"") == std::string::npos) continue;
    ++bold;
    EXPECT_LE(code_points(c.text) * 14 * 0.75, opt.width - 2.0 * opt.margin) << c.text;
  }
  EXPECT_EQ(bold, 3);
  EXPECT_NE(svg.find("\xE2\x80\xA6<title>word0 word1 "), std::string::npos) << svg;
}

TEST(GraphSvg, EmptyAndSingleNodeGraphs) {
  const std::string empty = graph_to_svg(GoalGraph(2));
  EXPECT_EQ(empty.rfind("<svg", 0), 0u);
  EXPECT_EQ(count(empty, "<circle"), 0);
  EXPECT_EQ(count(empty, "<line"), 0);

  GoalGraph g(1);
  double x = 3;
  g.add_node({0}, &x);
  SvgOptions opt;
  opt.plan = {0};
  const std::string one = graph_to_svg(g, nullptr, opt);
  EXPECT_EQ(count(one, "<circle"), 1);
  EXPECT_EQ(count(one, "<polyline class=\"plan\""), 1);
  EXPECT_EQ(one.find("nan"), std::string::npos) << one;
  EXPECT_EQ(one.find("inf"), std::string::npos) << one;
}

}  // namespace
}  // namespace dgrl
