#include "viz/graph_dot.h"

#include <gtest/gtest.h>

#include <cctype>
#include <sstream>
#include <string>
#include <vector>

namespace dgrl {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string line; std::getline(is, line);) out.push_back(line);
  return out;
}

bool is_edge_line(const std::string& l) { return l.find(" -> ") != std::string::npos; }
// "  n<index> [...]", not the "  node [...]" defaults line
bool is_node_line(const std::string& l) {
  return l.rfind("  n", 0) == 0 && l.size() > 3 && std::isdigit(static_cast<unsigned char>(l[3])) &&
         !is_edge_line(l);
}

TEST(GraphDot, OneLinePerNodeAndUsableEdge) {
  GoalGraph g(2);
  std::vector<std::vector<double>> pts = {{1.5, 2}, {-3, 0.25}, {0, 0}};
  g.add_node({0, 1}, pts[0].data());
  g.add_node({2, 3}, pts[1].data());
  g.add_node({4, 5}, pts[2].data());
  g.add_node({0, 1}, pts[0].data());
  g.add_edge_observation({0, 1}, {2, 3}, 2);
  g.add_edge_observation({2, 3}, {4, 5}, 1);
  g.add_edge_observation({4, 5}, {0, 1}, 3);
  g.set_edge_cost(g.find_edge(1, 2), 0.5);
  g.prune_edge(g.find_edge(2, 0));  // pruned: not drawn

  const std::string dot = graph_to_dot(g);
  const auto lines = lines_of(dot);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines.front(), "digraph goal_graph {");
  EXPECT_EQ(lines.back(), "}");
  int nodes = 0, edges = 0;
  for (const auto& l : lines) {
    nodes += is_node_line(l);
    edges += is_edge_line(l);
  }
  EXPECT_EQ(nodes, 3);
  EXPECT_EQ(edges, 2);
  EXPECT_NE(dot.find("  n0 [label=\"0-1\", pos=\"1.5,2!\", visits=2];"), std::string::npos) << dot;
  EXPECT_NE(dot.find("  n1 [label=\"2-3\", pos=\"-3,0.25!\", visits=1];"), std::string::npos);
  EXPECT_NE(dot.find("  n0 -> n1 [label=\"2\"];"), std::string::npos) << dot;
  EXPECT_NE(dot.find("  n1 -> n2 [label=\"0.5\"];"), std::string::npos) << dot;
  EXPECT_EQ(dot.find("n2 -> n0"), std::string::npos);
}

TEST(GraphDot, EmptyAndOneDimensionalGraphs) {
  const auto empty = lines_of(graph_to_dot(GoalGraph(2)));
  for (const auto& l : empty) EXPECT_FALSE(is_node_line(l) || is_edge_line(l)) << l;

  GoalGraph g(1);
  double x = 4;
  g.add_node({7}, &x);
  EXPECT_NE(graph_to_dot(g).find("pos=\"4,0!\""), std::string::npos);
}

}  // namespace
}  // namespace dgrl
