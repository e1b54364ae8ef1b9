#include "viz/graph_export.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/xml.h"
#include "test_util.h"

namespace dgrl {
namespace {

// three nodes, three edges: one plain, one with an overridden cost, one pruned
GoalGraph small_graph() {
  GoalGraph g(2);
  std::vector<std::vector<double>> pts = {{1.5, 2}, {-3, 0.1}, {0, 0}};
  g.add_node({0, 1}, pts[0].data());
  g.add_node({2, 3}, pts[1].data());
  g.add_node({4, 5}, pts[2].data());
  g.add_node({0, 1}, pts[0].data());
  g.add_edge_observation({0, 1}, {2, 3}, 2);
  g.add_edge_observation({2, 3}, {4, 5}, 1);
  g.add_edge_observation({4, 5}, {0, 1}, 3);
  g.set_edge_cost(g.find_edge(1, 2), 0.5);
  g.prune_edge(g.find_edge(2, 0));
  return g;
}

TEST(GraphML, EveryNodeAndEveryEdge) {
  const GoalGraph g = small_graph();
  const std::string x = graph_to_graphml(g);
  EXPECT_EQ(x.rfind("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<graphml", 0), 0u) << x;
  EXPECT_NE(x.find("xmlns=\"http://graphml.graphdrawing.org/xmlns\""), std::string::npos);
  EXPECT_NE(x.find("<graph id=\"goal_graph\" edgedefault=\"directed\">"), std::string::npos);
  EXPECT_EQ(x.substr(x.size() - 11), "</graphml>\n");
  EXPECT_EQ(count(x, "<node "), g.num_nodes());
  EXPECT_EQ(count(x, "<edge "), g.num_edges());  // pruned edge included
  EXPECT_EQ(count(x, "</node>"), g.num_nodes());
  EXPECT_EQ(count(x, "</edge>"), g.num_edges());
  EXPECT_EQ(count(x, "<key "), 10);
  for (const char* key :
       {"<key id=\"code\" for=\"node\" attr.name=\"code\" attr.type=\"string\"/>",
        "<key id=\"visits\" for=\"node\" attr.name=\"visits\" attr.type=\"long\"/>",
        "<key id=\"x\" for=\"node\" attr.name=\"x\" attr.type=\"double\"/>",
        "<key id=\"y\" for=\"node\" attr.name=\"y\" attr.type=\"double\"/>",
        "<key id=\"count\" for=\"edge\" attr.name=\"count\" attr.type=\"long\"/>",
        "<key id=\"mean_steps\" for=\"edge\" attr.name=\"mean_steps\" attr.type=\"double\"/>",
        "<key id=\"min_steps\" for=\"edge\" attr.name=\"min_steps\" attr.type=\"int\"/>",
        "<key id=\"cost\" for=\"edge\" attr.name=\"cost\" attr.type=\"double\"/>",
        "<key id=\"usable\" for=\"edge\" attr.name=\"usable\" attr.type=\"boolean\"/>"}) {
    EXPECT_NE(x.find(key), std::string::npos) << key;
  }
  EXPECT_NE(x.find("<node id=\"n0\"><data key=\"code\">0-1</data><data key=\"visits\">2</data>"
                   "<data key=\"x\">1.5</data><data key=\"y\">2</data></node>"),
            std::string::npos)
      << x;
  // shortest exact text: 0.1, not 0.10000000000000001
  EXPECT_NE(x.find("<data key=\"y\">0.1</data>"), std::string::npos) << x;
  EXPECT_NE(x.find("<edge id=\"e1\" source=\"n1\" target=\"n2\"><data key=\"count\">1</data>"
                   "<data key=\"mean_steps\">1</data><data key=\"min_steps\">1</data>"
                   "<data key=\"cost\">0.5</data><data key=\"usable\">true</data>"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<edge id=\"e2\" source=\"n2\" target=\"n0\"><data key=\"count\">1</data>"
                   "<data key=\"mean_steps\">3</data><data key=\"min_steps\">3</data>"
                   "<data key=\"cost\">3</data><data key=\"usable\">false</data>"
                   "<data key=\"pruned\">true</data></edge>"),
            std::string::npos)
      << x;
}

TEST(GraphML, RareEdgesAreNotUsableButListed) {
  GraphSettings s;
  s.min_edge_count = 2;
  GoalGraph g(1, s);
  double a = 0, b = 1;
  g.add_node({0}, &a);
  g.add_node({1}, &b);
  g.add_edge_observation({0}, {1}, 1);
  const std::string x = graph_to_graphml(g);
  EXPECT_EQ(count(x, "<edge "), 1);
  EXPECT_NE(x.find("<data key=\"usable\">false</data><data key=\"pruned\">false</data>"),
            std::string::npos)
      << x;
  EXPECT_NE(x.find("<data key=\"y\">0</data>"), std::string::npos);  // goal_dim 1

  const std::string empty = graph_to_graphml(GoalGraph(2));
  EXPECT_EQ(count(empty, "<node "), 0);
  EXPECT_EQ(count(empty, "<edge "), 0);
}

TEST(Xml, EscapesSpecialCharacters) {
  EXPECT_EQ(xml_escape("a<b>&\"c'd"), "a&lt;b&gt;&amp;&quot;c&apos;d");
  EXPECT_EQ(xml_escape(std::string("x\x01y\tz\n", 6)), "x y\tz\n");
  EXPECT_EQ(xml_escape("caf\xc3\xa9"), "caf\xc3\xa9");  // UTF-8 passes through
}

}  // namespace
}  // namespace dgrl
