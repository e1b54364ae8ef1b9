#include "graph/goal_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "core/error.h"

namespace dgrl {
namespace {

// Codes A..D as one-entry tuples; goal_dim 1 with achieved goal = step index, so node means are
// easy to check by hand.
const CodeTuple A{0}, B{1}, C{2}, D{3};

GoalGraph episode_graph(int window, const std::vector<CodeTuple>& codes,
                        const std::string& edge_cost = "mean_steps") {
  GraphSettings s;
  s.window = window;
  s.edge_cost = parse_enum(edge_cost_names(), "graph.edge_cost", edge_cost);
  GoalGraph g(1, s);
  std::vector<double> achieved(codes.size());
  for (size_t t = 0; t < codes.size(); ++t) achieved[t] = static_cast<double>(t);
  g.observe_episode(codes, achieved.data());
  return g;
}

const GraphEdge& edge_of(const GoalGraph& g, const CodeTuple& a, const CodeTuple& b) {
  int e = g.find_edge(g.find(a), g.find(b));
  EXPECT_GE(e, 0) << to_string(a) << " -> " << to_string(b) << " missing";
  static const GraphEdge kNone;
  return e >= 0 ? g.edge(e) : kNone;
}

TEST(GoalGraph, EdgesFromHandMadeEpisode) {
  // Worked by hand with window 3:
  //   t=0 A: B@1, (A@2 self), C@3      t=1 B: A@1, C@2, (B@3 self)
  //   t=2 A: C@1, B@2, D@3             t=3 C: B@1, D@2          t=4 B: D@1
  GoalGraph g = episode_graph(3, {A, B, A, C, B, D});
  EXPECT_EQ(g.num_nodes(), 4);
  EXPECT_EQ(g.num_edges(), 8);

  struct Want {
    CodeTuple a, b;
    long long count;
    int min_steps;
    double mean_steps;
  };
  const std::vector<Want> want = {
      {A, B, 2, 1, 1.5}, {A, C, 2, 1, 2.0}, {A, D, 1, 3, 3.0}, {B, A, 1, 1, 1.0},
      {B, C, 1, 2, 2.0}, {B, D, 1, 1, 1.0}, {C, B, 1, 1, 1.0}, {C, D, 1, 2, 2.0},
  };
  for (const Want& w : want) {
    SCOPED_TRACE(to_string(w.a) + " -> " + to_string(w.b));
    const GraphEdge& e = edge_of(g, w.a, w.b);
    EXPECT_EQ(e.count, w.count);
    EXPECT_EQ(e.min_steps, w.min_steps);
    EXPECT_DOUBLE_EQ(e.mean_steps, w.mean_steps);
    EXPECT_DOUBLE_EQ(e.cost, w.mean_steps);  // default edge_cost is mean_steps
    EXPECT_FALSE(e.pruned);
  }
  // No self-loops and nothing out of the last code.
  for (const GraphEdge& e : g.edges()) EXPECT_NE(e.from, e.to);
  EXPECT_TRUE(g.out_edges(g.find(D)).empty());

  // Node visits and running means of achieved goals (goal = step index).
  EXPECT_EQ(g.node(g.find(A)).visits, 2);
  EXPECT_DOUBLE_EQ(g.node(g.find(A)).mean_goal[0], 1.0);  // steps 0, 2
  EXPECT_EQ(g.node(g.find(B)).visits, 2);
  EXPECT_DOUBLE_EQ(g.node(g.find(B)).mean_goal[0], 2.5);  // steps 1, 4
  EXPECT_EQ(g.node(g.find(C)).visits, 1);
  EXPECT_DOUBLE_EQ(g.node(g.find(C)).mean_goal[0], 3.0);
  EXPECT_DOUBLE_EQ(g.node(g.find(D)).mean_goal[0], 5.0);
}

TEST(GoalGraph, OnlyFirstOccurrenceInWindowCounts) {
  // B appears at gaps 1, 2, 3 after A: one observation with gap 1, not three.
  GoalGraph g = episode_graph(3, {A, B, B, B});
  ASSERT_EQ(g.num_edges(), 1);
  const GraphEdge& e = edge_of(g, A, B);
  EXPECT_EQ(e.count, 1);
  EXPECT_EQ(e.min_steps, 1);
  EXPECT_DOUBLE_EQ(e.mean_steps, 1.0);
}

TEST(GoalGraph, WindowIsRespected) {
  // B is 5 steps after A and only 3..4 steps after most C's: with window 3 only the last C sees
  // it, and A never does.
  GoalGraph g = episode_graph(3, {A, C, C, C, C, B});
  EXPECT_EQ(g.find_edge(g.find(A), g.find(B)), -1);
  const GraphEdge& ac = edge_of(g, A, C);
  EXPECT_EQ(ac.count, 1);
  EXPECT_EQ(ac.min_steps, 1);
  const GraphEdge& cb = edge_of(g, C, B);
  // C at t=2 (gap 3), t=3 (gap 2), t=4 (gap 1); C at t=1 is 4 steps away.
  EXPECT_EQ(cb.count, 3);
  EXPECT_EQ(cb.min_steps, 1);
  EXPECT_DOUBLE_EQ(cb.mean_steps, 2.0);

  GoalGraph wide = episode_graph(5, {A, C, C, C, C, B});
  EXPECT_EQ(edge_of(wide, A, B).min_steps, 5);
}

TEST(GoalGraph, EpisodeWithOneCodeMakesNoEdges) {
  GoalGraph g = episode_graph(5, {A, A, A});
  EXPECT_EQ(g.num_nodes(), 1);
  EXPECT_EQ(g.num_edges(), 0);
  EXPECT_EQ(g.node(0).visits, 3);
  EXPECT_DOUBLE_EQ(g.node(0).mean_goal[0], 1.0);
  g.observe_episode({}, nullptr);  // empty episode: no-op
  EXPECT_EQ(g.num_nodes(), 1);
}

TEST(GoalGraph, EdgeCostModes) {
  const std::vector<CodeTuple> ep = {A, B, A, C, B, D};
  GoalGraph mean = episode_graph(3, ep, "mean_steps");
  GoalGraph min = episode_graph(3, ep, "min_steps");
  GoalGraph unit = episode_graph(3, ep, "unit");
  EXPECT_DOUBLE_EQ(edge_of(mean, A, B).cost, 1.5);
  EXPECT_DOUBLE_EQ(edge_of(min, A, B).cost, 1.0);
  EXPECT_DOUBLE_EQ(edge_of(unit, A, B).cost, 1.0);
  EXPECT_DOUBLE_EQ(edge_of(mean, A, D).cost, 3.0);
  EXPECT_DOUBLE_EQ(edge_of(min, A, D).cost, 3.0);
  EXPECT_DOUBLE_EQ(edge_of(unit, A, D).cost, 1.0);
}

TEST(GoalGraph, UnknownEdgeCostThrows) {
  // the config's word is parsed once, through the names table
  try {
    parse_enum(edge_cost_names(), "graph.edge_cost", "euclid");
    FAIL() << "expected dgrl::Error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "graph.edge_cost: unknown value 'euclid' (expected one of {mean_steps, "
                 "min_steps, unit, critic})");
  }
  GraphSettings w;
  w.window = 0;
  EXPECT_THROW(GoalGraph(2, w), Error);
  EXPECT_THROW(GoalGraph(0), Error);
}

TEST(GoalGraph, SetEdgeCostSurvivesLaterObservations) {
  GoalGraph g = episode_graph(3, {A, B, A, C, B, D});
  int ab = g.find_edge(g.find(A), g.find(B));
  int ac = g.find_edge(g.find(A), g.find(C));
  g.set_edge_cost(ab, 7.25);
  std::vector<double> goals = {0, 1};
  g.observe_episode({A, B}, goals.data());
  g.observe_episode({A, C}, goals.data());
  EXPECT_EQ(g.edge(ab).count, 3);
  EXPECT_DOUBLE_EQ(g.edge(ab).mean_steps, (1 + 2 + 1) / 3.0);
  EXPECT_DOUBLE_EQ(g.edge(ab).cost, 7.25);  // user cost kept
  EXPECT_TRUE(g.edge(ab).cost_overridden);
  EXPECT_DOUBLE_EQ(g.edge(ac).cost, (3 + 1 + 1) / 3.0);  // recomputed from the new mean

  EXPECT_THROW(g.set_edge_cost(ab, -1), Error);
  EXPECT_THROW(g.set_edge_cost(ab, std::nan("")), Error);
  EXPECT_THROW(g.set_edge_cost(g.num_edges(), 1), Error);
  EXPECT_THROW(g.prune_edge(-1), Error);
}

TEST(GoalGraph, BadEpisodeThrowsAndLeavesGraphUnchanged) {
  GoalGraph g(2);
  std::vector<double> goals = {0, 0, 1, 1, 2, 2};
  g.observe_episode({{0, 0}, {0, 1}}, goals.data());
  const std::string before = g.to_json();
  EXPECT_THROW(g.observe_episode({{0, 0}, {0, 1, 2}}, goals.data()), Error);  // length mismatch
  EXPECT_THROW(g.observe_episode({{0, 0}, {-1, 1}}, goals.data()), Error);    // negative entry
  EXPECT_THROW(g.observe_episode({{0, 0}, {}}, goals.data()), Error);         // empty code
  EXPECT_THROW(g.observe_episode({{0, 0}, {1, 1}}, nullptr), Error);
  std::vector<double> bad = {0, 0, NAN, 1};
  EXPECT_THROW(g.observe_episode({{0, 0}, {1, 1}}, bad.data()), Error);
  EXPECT_EQ(g.to_json(), before);

  GoalGraph fresh(2);
  EXPECT_THROW(fresh.observe_episode({{0}, {0, 1}}, goals.data()), Error);
  EXPECT_EQ(fresh.num_nodes(), 0);
}

TEST(GoalGraph, AddNodeAndEdgeObservation) {
  GoalGraph g(2);
  std::vector<double> p = {1, 2}, q = {3, 4};
  EXPECT_EQ(g.add_node({5}, p.data()), 0);
  EXPECT_EQ(g.add_node({6}, q.data()), 1);
  EXPECT_EQ(g.add_node({5}, q.data()), 0);
  EXPECT_EQ(g.node(0).visits, 2);
  EXPECT_DOUBLE_EQ(g.node(0).mean_goal[0], 2.0);
  EXPECT_DOUBLE_EQ(g.node(0).mean_goal[1], 3.0);
  g.add_edge_observation({5}, {6}, 4);
  g.add_edge_observation({5}, {6}, 2);
  ASSERT_EQ(g.num_edges(), 1);
  EXPECT_EQ(g.edge(0).count, 2);
  EXPECT_EQ(g.edge(0).min_steps, 2);
  EXPECT_DOUBLE_EQ(g.edge(0).mean_steps, 3.0);
  EXPECT_THROW(g.add_edge_observation({5}, {7}, 1), Error);  // unknown node
  EXPECT_THROW(g.add_edge_observation({5}, {5}, 1), Error);  // self-loop
  EXPECT_THROW(g.add_edge_observation({5}, {6}, 0), Error);  // bad gap
  g.clear();
  EXPECT_EQ(g.num_nodes(), 0);
  EXPECT_EQ(g.num_edges(), 0);
  EXPECT_EQ(g.find({5}), -1);
}

TEST(GoalGraph, NearestNode) {
  GoalGraph g(2);
  EXPECT_EQ(g.nearest_node(std::vector<double>{0, 0}.data()), -1);
  std::vector<std::vector<double>> pts = {{0, 0}, {10, 0}, {0, 10}, {5, 5}};
  for (int i = 0; i < 4; ++i) g.add_node({i}, pts[i].data());
  EXPECT_EQ(g.nearest_node(std::vector<double>{1, -1}.data()), 0);
  EXPECT_EQ(g.nearest_node(std::vector<double>{9, 1}.data()), 1);
  EXPECT_EQ(g.nearest_node(std::vector<double>{4, 6}.data()), 3);
  EXPECT_EQ(g.nearest_node(std::vector<double>{0, 9}.data()), 2);
}

TEST(GoalGraph, UsableAndConnectedComponents) {
  GraphSettings s;
  s.min_edge_count = 2;
  GoalGraph g(2, s);
  std::vector<double> p = {0, 0};
  for (int i = 0; i < 7; ++i) g.add_node({i}, p.data());
  auto twice = [&](int a, int b) {
    g.add_edge_observation({a}, {b}, 1);
    g.add_edge_observation({a}, {b}, 1);
  };
  twice(0, 1);
  twice(2, 1);  // weakly connects 2 to {0, 1} against the edge direction
  twice(3, 4);
  twice(4, 5);
  g.add_edge_observation({5}, {6}, 1);  // seen once: below min_edge_count
  // {0,1,2}, {3,4,5}, {6}
  EXPECT_EQ(g.connected_components(), 3);
  EXPECT_FALSE(g.usable(g.find_edge(5, 6)));
  EXPECT_FALSE(g.usable(-1));
  EXPECT_FALSE(g.usable(g.num_edges()));

  g.prune_edge(g.find_edge(4, 5));
  EXPECT_FALSE(g.usable(g.find_edge(4, 5)));
  EXPECT_TRUE(g.edge(g.find_edge(4, 5)).pruned);
  EXPECT_EQ(g.connected_components(), 4);  // {0,1,2}, {3,4}, {5}, {6}

  g.add_edge_observation({5}, {6}, 1);
  EXPECT_TRUE(g.usable(g.find_edge(5, 6)));
  EXPECT_EQ(g.connected_components(), 3);  // {0,1,2}, {3,4}, {5,6}
  EXPECT_EQ(GoalGraph(2).connected_components(), 0);
}

TEST(GoalGraph, HeuristicScaleOnKnownGraph) {
  GoalGraph g(2);
  std::vector<std::vector<double>> pts = {{0, 0}, {3, 4}, {3, 4}, {6, 8}};
  for (int i = 0; i < 4; ++i) g.add_node({i}, pts[i].data());
  EXPECT_EQ(g.heuristic_scale(), 0.0);  // no edges
  g.add_edge_observation({0}, {1}, 1);
  g.add_edge_observation({1}, {2}, 1);  // zero length: skipped
  g.add_edge_observation({2}, {3}, 1);
  EXPECT_NEAR(g.heuristic_scale(), 0.2, 1e-9);  // unit mean_steps costs over length 5
  g.set_edge_cost(g.find_edge(0, 1), 10);       // 10 / 5 = 2
  g.set_edge_cost(g.find_edge(1, 2), 0);        // would be 0 / 0
  g.set_edge_cost(g.find_edge(2, 3), 7.5);      // 7.5 / 5 = 1.5
  double s = g.heuristic_scale();
  EXPECT_NEAR(s, 1.5, 1e-9);
  EXPECT_LE(s * 5, 7.5);
  g.prune_edge(g.find_edge(2, 3));
  EXPECT_NEAR(g.heuristic_scale(), 2.0, 1e-9);
  g.prune_edge(g.find_edge(0, 1));
  EXPECT_EQ(g.heuristic_scale(), 0.0);  // only the zero-length edge is left
}

// ---- JSON ----

GoalGraph sample_graph() {
  GraphSettings s;
  s.window = 4;
  s.edge_cost = EdgeCost::kMinSteps;
  s.min_edge_count = 1;
  GoalGraph g(2, s);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> code(0, 3);
  std::uniform_real_distribution<double> pos(-1, 1);
  for (int ep = 0; ep < 6; ++ep) {
    std::vector<CodeTuple> codes;
    std::vector<double> goals;
    for (int t = 0; t < 20; ++t) {
      codes.push_back({code(rng), code(rng)});
      goals.push_back(pos(rng) / 3.0);  // non-round doubles test exact round trip
      goals.push_back(pos(rng) * 1e-7);
    }
    g.observe_episode(codes, goals.data());
  }
  g.prune_edge(1);
  g.set_edge_cost(2, 0.1 + 0.2);
  return g;
}

TEST(GoalGraphJson, RoundTripIsIdentical) {
  GoalGraph g = sample_graph();
  ASSERT_GT(g.num_nodes(), 4);
  ASSERT_GT(g.num_edges(), 4);
  std::string text = g.to_json();
  GoalGraph h = GoalGraph::from_json(text, "sample.json");
  EXPECT_EQ(h.goal_dim(), g.goal_dim());
  EXPECT_EQ(h.settings().window, 4);
  EXPECT_EQ(h.settings().edge_cost, EdgeCost::kMinSteps);
  EXPECT_EQ(h.settings().min_edge_count, 1);
  ASSERT_EQ(h.num_nodes(), g.num_nodes());
  ASSERT_EQ(h.num_edges(), g.num_edges());
  for (int i = 0; i < g.num_nodes(); ++i) {
    EXPECT_EQ(h.node(i).code, g.node(i).code);
    EXPECT_EQ(h.node(i).visits, g.node(i).visits);
    EXPECT_EQ(h.node(i).mean_goal, g.node(i).mean_goal);  // bit-identical doubles
    EXPECT_EQ(h.find(g.node(i).code), i);
  }
  for (int e = 0; e < g.num_edges(); ++e) {
    const GraphEdge &a = g.edge(e), &b = h.edge(e);
    EXPECT_EQ(a.from, b.from);
    EXPECT_EQ(a.to, b.to);
    EXPECT_EQ(a.count, b.count);
    EXPECT_EQ(a.min_steps, b.min_steps);
    EXPECT_EQ(a.mean_steps, b.mean_steps);
    EXPECT_EQ(a.cost, b.cost);
    EXPECT_EQ(a.pruned, b.pruned);
    EXPECT_EQ(a.cost_overridden, b.cost_overridden);
    EXPECT_EQ(h.find_edge(a.from, a.to), e);
  }
  for (int i = 0; i < g.num_nodes(); ++i) EXPECT_EQ(h.out_edges(i), g.out_edges(i));
  EXPECT_EQ(h.to_json(), text);
  // to_json writes element by element; the text is the compact dump of the whole document (the
  // file format graph.json has always had)
  EXPECT_EQ(text, nlohmann::json::parse(text).dump() + "\n");
  // The loaded graph keeps learning like the original.
  std::vector<double> goals = {0, 0, 1, 1};
  g.observe_episode({g.node(0).code, g.node(1).code}, goals.data());
  h.observe_episode({h.node(0).code, h.node(1).code}, goals.data());
  EXPECT_EQ(h.to_json(), g.to_json());

  GoalGraph empty(3);
  GoalGraph e2 = GoalGraph::from_json(empty.to_json(), "empty.json");
  EXPECT_EQ(e2.goal_dim(), 3);
  EXPECT_EQ(e2.num_nodes(), 0);
}

// Replaces the first occurrence of `from`, failing the test if it is absent.
std::string replace_first(std::string text, const std::string& from, const std::string& to) {
  size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the sample";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Expects from_json to throw dgrl::Error whose one-line message names the source and contains
// `want`.
void expect_load_error(const std::string& text, const std::string& want) {
  SCOPED_TRACE(want);
  try {
    GoalGraph::from_json(text, "bad.json");
    ADD_FAILURE() << "expected dgrl::Error";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_EQ(msg.rfind("bad.json: ", 0), 0u) << msg;
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
}

// from_json reads the edges while parsing, before the nodes that follow them in the file: a file
// with its keys in another order, or with a key repeated, still loads as a parsed document would.
TEST(GoalGraphJson, KeyOrderAndRepeatedKeys) {
  GoalGraph g = sample_graph();
  const std::string text = g.to_json();
  nlohmann::json doc = nlohmann::json::parse(text);
  // nodes before edges, the way a hand-written or other tool's file may put them
  std::string reordered = "{\"nodes\":" + doc["nodes"].dump() + ",\"version\":1,\"goal_dim\":2," +
                          "\"settings\":" + doc["settings"].dump() +
                          ",\"format\":\"dgrl-goal-graph\",\"edges\":" + doc["edges"].dump() + "}";
  EXPECT_EQ(GoalGraph::from_json(reordered, "reordered.json").to_json(), text);
  // a repeated "edges" key: the last value counts (each value's elements are checked as read)
  std::string repeated = text;
  repeated.insert(1, "\"edges\":[" + doc["edges"][0].dump() + "],");
  EXPECT_EQ(GoalGraph::from_json(repeated, "repeated.json").to_json(), text);
  // an "edges" key below the top level is not the graph's edge list
  std::string nested = replace_first(text, "\"settings\":{", "\"settings\":{\"edges\":[1],");
  EXPECT_EQ(GoalGraph::from_json(nested, "nested.json").num_edges(), g.num_edges());
}

TEST(GoalGraphJson, CorruptedInputsThrow) {
  GoalGraph g(2);
  std::vector<double> goals = {0, 0, 1, 0, 1, 1};
  g.observe_episode({{0, 0}, {0, 1}, {1, 1}}, goals.data());
  const std::string ok = g.to_json();
  ASSERT_NO_THROW(GoalGraph::from_json(ok, "ok.json"));

  expect_load_error("", "invalid JSON at byte");
  expect_load_error(ok.substr(0, ok.size() / 2), "invalid JSON at byte");
  expect_load_error("{\"format\": }", "invalid JSON at byte 12: parse error at line 1, column 12");
  expect_load_error("[1, 2]", "(top level): is array");
  expect_load_error("{}", "format: missing");
  expect_load_error(replace_first(ok, "\"dgrl-goal-graph\"", "\"other\""), "format: is 'other'");
  expect_load_error(replace_first(ok, "\"version\":1", "\"version\":2"), "version: is 2");
  expect_load_error(replace_first(ok, "\"version\":1", "\"version\":\"1\""), "version: is string");
  expect_load_error(replace_first(ok, "\"goal_dim\":2", "\"goal_dim\":0"), "goal_dim: is 0");
  expect_load_error(
      replace_first(ok, "\"edge_cost\":\"mean_steps\"", "\"edge_cost\":\"manhattan\""),
      "settings.edge_cost: unknown value 'manhattan' (expected one of");
  expect_load_error(replace_first(ok, "\"window\":5", "\"window\":-3"), "settings.window");
  expect_load_error(replace_first(ok, "\"from\":0", "\"from\":99"), "edges[0].from: is 99");
  expect_load_error(replace_first(ok, "\"to\":1", "\"to\":-1"), "edges[0].to: is -1");
  expect_load_error(replace_first(ok, "\"to\":1", "\"to\":0"), "edges[0]: is a self-loop");
  expect_load_error(replace_first(ok, "\"count\":1", "\"count\":-5"), "edges[0].count: is -5");
  expect_load_error(replace_first(ok, "\"count\":1", "\"count\":1.5"), "edges[0].count: is number");
  expect_load_error(replace_first(ok, "\"cost\":1.0", "\"cost\":-1.0"), "edges[0].cost: is -1");
  expect_load_error(replace_first(ok, "\"cost\":1.0", "\"cost\":1e999"), "number overflow");
  expect_load_error(replace_first(ok, "\"pruned\":false", "\"pruned\":0"), "edges[0].pruned");
  // elements that are not objects, after the sample's three edges: named by their index
  expect_load_error(replace_first(ok, "\"edges\":[{", "\"edges\":[{\"x\":0},{"),
                    "edges[0].from: missing");
  expect_load_error(replace_first(ok, "}],\"format\"", "},7],\"format\""),
                    "edges[3]: is number (expected an object");
  expect_load_error(replace_first(ok, "}],\"format\"", "},[1]],\"format\""), "edges[3]: is array");
  expect_load_error(replace_first(ok, "\"edges\":[", "\"edges\":{\"a\":["), "invalid JSON");
  expect_load_error(replace_first(ok, "\"edges\":[", "\"edges\":3,\"x\":["), "edges: is number");
  expect_load_error(replace_first(ok, "\"code\":[0,1]", "\"code\":[0,1,2]"),
                    "nodes[1].code: has 3 entries");
  expect_load_error(replace_first(ok, "\"code\":[0,1]", "\"code\":[0,0]"),
                    "nodes[1].code: repeats code 0-0");
  expect_load_error(replace_first(ok, "\"code\":[0,1]", "\"code\":[0,-1]"), "nodes[1].code[1]");
  expect_load_error(replace_first(ok, "\"code\":[0,1]", "\"code\":[]"), "nodes[1].code: is empty");
  expect_load_error(replace_first(ok, "\"visits\":1", "\"visits\":-1"), "nodes[0].visits");
  expect_load_error(replace_first(ok, "\"mean_goal\":[0.0,0.0]", "\"mean_goal\":[0.0]"),
                    "nodes[0].mean_goal: has 1 entries");
  expect_load_error(replace_first(ok, "\"mean_goal\":[0.0,0.0]", "\"mean_goal\":[0.0,null]"),
                    "nodes[0].mean_goal[1]: is null");
  expect_load_error(replace_first(ok, "\"min_steps\":1", "\"min_steps\":99999999999"),
                    "edges[0].min_steps");
  expect_load_error(replace_first(ok, "\"nodes\":[", "\"nodes\":{\"x\":["), "invalid JSON");
  expect_load_error(replace_first(ok, "\"nodes\":", "\"nodez\":"), "nodes: missing");
  expect_load_error(replace_first(ok, "\"edge_cost\"", "\"edge_kost\""),
                    "settings.edge_cost: missing");
  // An escaped newline in a value must not break the one-line message.
  expect_load_error(replace_first(ok, "\"edge_cost\":\"mean_steps\"", "\"edge_cost\":\"a\\nb\""),
                    "unknown value 'a\\x0ab'");
  // Deep nesting must not overflow the stack.
  expect_load_error(std::string(200000, '['), "invalid JSON");
  expect_load_error(std::string(100000, '[') + std::string(100000, ']'), "(top level)");
}

TEST(GoalGraphJson, RandomByteCorruptionNeverCrashes) {
  const std::string ok = sample_graph().to_json();
  std::mt19937 rng(123);
  std::uniform_int_distribution<size_t> where(0, ok.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  int loaded = 0, rejected = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    std::string text = ok;
    const int flips = 1 + trial % 3;
    for (int k = 0; k < flips; ++k) text[where(rng)] = static_cast<char>(byte(rng));
    try {
      GoalGraph g = GoalGraph::from_json(text, "fuzz.json");
      ++loaded;
      // Whatever loads is internally consistent.
      for (const GraphEdge& e : g.edges()) {
        ASSERT_GE(e.from, 0);
        ASSERT_LT(e.to, g.num_nodes());
        ASSERT_GE(e.cost, 0);
      }
    } catch (const Error&) {
      ++rejected;
    } catch (const std::exception& e) {
      FAIL() << "non-dgrl exception: " << e.what();
    }
  }
  EXPECT_GT(rejected, 0);
  EXPECT_EQ(loaded + rejected, 1500);
}

}  // namespace
}  // namespace dgrl
