#include "graph/search.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace dgrl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

double dist2d(const GoalGraph& g, int a, int b) {
  const std::vector<double>&p = g.node(a).mean_goal, &q = g.node(b).mean_goal;
  return std::hypot(p[0] - q[0], p[1] - q[1]);
}

// A random graph with 2-D prototypes and costs >= scale * Euclidean length, some edges pruned,
// some seen too rarely to be usable, and (being sparse) some unreachable pairs.
GoalGraph random_graph(std::mt19937& rng) {
  std::uniform_int_distribution<int> num_nodes(2, 30);
  std::uniform_real_distribution<double> u(0, 1);
  GraphSettings s;
  s.min_edge_count = u(rng) < 0.5 ? 1 : 2;
  GoalGraph g(2, s);
  const int n = num_nodes(rng);
  for (int i = 0; i < n; ++i) {
    std::vector<double> p = {10 * u(rng), 10 * u(rng)};
    g.add_node({i, i % 3}, p.data());
  }
  const double density = 0.03 + 0.2 * u(rng);
  const double scale = 0.5 + 2 * u(rng);  // costs are `scale` times longer than distances at least
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      if (a == b || u(rng) >= density) continue;
      const CodeTuple &ca = g.node(a).code, &cb = g.node(b).code;
      g.add_edge_observation(ca, cb, 1);
      if (u(rng) < 0.8) g.add_edge_observation(ca, cb, 2);  // else unusable when min count 2
      const int e = g.find_edge(a, b);
      // A quarter of the edges are tight (cost == scale * length), the rest longer.
      const double slack = u(rng) < 0.25 ? 0.0 : 3 * u(rng);
      g.set_edge_cost(e, scale * dist2d(g, a, b) * (1 + slack));
      if (u(rng) < 0.1) g.prune_edge(e);
    }
  }
  return g;
}

// All-pairs shortest path costs over usable edges.
std::vector<std::vector<double>> floyd_warshall(const GoalGraph& g) {
  const int n = g.num_nodes();
  std::vector<std::vector<double>> d(n, std::vector<double>(n, kInf));
  for (int i = 0; i < n; ++i) d[i][i] = 0;
  for (int e = 0; e < g.num_edges(); ++e) {
    if (g.usable(e)) d[g.edge(e).from][g.edge(e).to] = g.edge(e).cost;
  }
  for (int k = 0; k < n; ++k)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (d[i][k] + d[k][j] < d[i][j]) d[i][j] = d[i][k] + d[k][j];
  return d;
}

// The path runs from -> to over usable edges and its costs add up to r.cost.
void expect_valid_path(const GoalGraph& g, const PlanResult& r, int from, int to) {
  ASSERT_FALSE(r.path.empty());
  EXPECT_EQ(r.path.front(), from);
  EXPECT_EQ(r.path.back(), to);
  double sum = 0;
  for (size_t i = 0; i + 1 < r.path.size(); ++i) {
    int e = g.find_edge(r.path[i], r.path[i + 1]);
    ASSERT_GE(e, 0) << "no edge " << r.path[i] << " -> " << r.path[i + 1];
    EXPECT_TRUE(g.usable(e)) << "edge " << e << " is not usable";
    sum += g.edge(e).cost;
  }
  EXPECT_NEAR(sum, r.cost, 1e-9 * std::max(1.0, r.cost));
}

TEST(Search, DijkstraAndAStarMatchFloydWarshall) {
  std::mt19937 rng(2024);
  long long dijkstra_expanded = 0, astar_expanded = 0;
  int found = 0, unreachable = 0;
  for (int graph = 0; graph < 200; ++graph) {
    GoalGraph g = random_graph(rng);
    const auto best = floyd_warshall(g);
    const double scale = g.heuristic_scale();
    // The heuristic is admissible edge by edge.
    for (int e = 0; e < g.num_edges(); ++e) {
      if (g.usable(e)) {
        ASSERT_LE(scale * dist2d(g, g.edge(e).from, g.edge(e).to), g.edge(e).cost);
      }
    }
    for (int to = 0; to < g.num_nodes(); ++to) {
      const std::vector<double> back = costs_to(g, to);
      ASSERT_EQ(back.size(), static_cast<size_t>(g.num_nodes()));
      for (int from = 0; from < g.num_nodes(); ++from) {
        SCOPED_TRACE("graph " + std::to_string(graph) + ": " + std::to_string(from) + " -> " +
                     std::to_string(to));
        const double want = best[from][to];
        const PlanResult d = dijkstra(g, from, to);
        const PlanResult a = astar(g, from, to);
        const PlanResult a2 = astar(g, from, to, scale);
        if (std::isinf(want)) {
          ++unreachable;
          EXPECT_EQ(d.status, SearchStatus::kUnreachable);
          EXPECT_EQ(a.status, SearchStatus::kUnreachable);
          EXPECT_TRUE(d.path.empty());
          EXPECT_TRUE(a.path.empty());
          EXPECT_TRUE(std::isinf(back[from]));
          continue;
        }
        ++found;
        ASSERT_EQ(d.status, SearchStatus::kFound);
        ASSERT_EQ(a.status, SearchStatus::kFound);
        EXPECT_TRUE(static_cast<bool>(a));
        EXPECT_NEAR(d.cost, want, 1e-9);
        EXPECT_NEAR(a.cost, want, 1e-9);
        EXPECT_NEAR(back[from], want, 1e-9);
        EXPECT_EQ(a2.path, a.path);
        expect_valid_path(g, d, from, to);
        expect_valid_path(g, a, from, to);
        EXPECT_GE(d.expanded, 1);
        EXPECT_GE(a.expanded, 1);
        dijkstra_expanded += d.expanded;
        astar_expanded += a.expanded;
      }
    }
  }
  // The random graphs must exercise both outcomes.
  EXPECT_GT(found, 1000);
  EXPECT_GT(unreachable, 1000);
  EXPECT_LE(astar_expanded, dijkstra_expanded);
  RecordProperty("dijkstra_expanded", std::to_string(dijkstra_expanded));
  RecordProperty("astar_expanded", std::to_string(astar_expanded));
}

// 0 -> 1 -> 3 costs 2, 0 -> 2 -> 3 costs 4, 4 is isolated.
GoalGraph diamond() {
  GoalGraph g(2);
  std::vector<std::vector<double>> pts = {{0, 0}, {1, 1}, {1, -1}, {2, 0}, {9, 9}};
  for (int i = 0; i < 5; ++i) g.add_node({i}, pts[i].data());
  auto edge = [&](int a, int b, double cost) {
    g.add_edge_observation({a}, {b}, 1);
    g.set_edge_cost(g.find_edge(a, b), cost);
  };
  edge(0, 1, 1);
  edge(1, 3, 1);
  edge(0, 2, 2);
  edge(2, 3, 2);
  return g;
}

TEST(Search, LimitsStopTheSearchWithoutAPath) {
  GoalGraph g(2);
  for (int i = 0; i < 200; ++i) {
    std::vector<double> p = {static_cast<double>(i), 0};
    g.add_node({i}, p.data());
    if (i > 0) g.add_edge_observation({i - 1}, {i}, 1);
  }
  PlanResult full = search(g, 0, 199, 0, {});
  ASSERT_EQ(full.status, SearchStatus::kFound);
  EXPECT_EQ(full.expanded, 200);
  SearchLimits few;
  few.max_expansions = 50;
  PlanResult cut = search(g, 0, 199, g.heuristic_scale(), few);
  EXPECT_EQ(cut.status, SearchStatus::kLimitReached);
  EXPECT_TRUE(cut.path.empty());
  EXPECT_EQ(cut.expanded, 50);
  EXPECT_FALSE(static_cast<bool>(cut));
  SearchLimits enough;
  enough.max_expansions = 200;  // the goal is settled by the 200th expansion
  EXPECT_EQ(search(g, 0, 199, 0, enough).status, SearchStatus::kFound);
}

TEST(Search, Statuses) {
  GoalGraph g = diamond();
  for (auto plan : {dijkstra, static_cast<PlanResult (*)(const GoalGraph&, int, int)>(astar)}) {
    EXPECT_EQ(plan(g, -1, 3).status, SearchStatus::kUnknownStart);
    EXPECT_EQ(plan(g, 5, 3).status, SearchStatus::kUnknownStart);
    EXPECT_EQ(plan(g, 7, 99).status, SearchStatus::kUnknownStart);  // start is checked first
    EXPECT_EQ(plan(g, 0, -1).status, SearchStatus::kUnknownGoal);
    EXPECT_EQ(plan(g, 0, 5).status, SearchStatus::kUnknownGoal);
    PlanResult un = plan(g, 0, 4);
    EXPECT_EQ(un.status, SearchStatus::kUnreachable);
    EXPECT_FALSE(static_cast<bool>(un));
    EXPECT_TRUE(un.path.empty());
    EXPECT_EQ(plan(g, 3, 0).status, SearchStatus::kUnreachable);  // edges are directed

    PlanResult self = plan(g, 2, 2);
    EXPECT_EQ(self.status, SearchStatus::kFound);
    EXPECT_EQ(self.path, std::vector<int>{2});
    EXPECT_EQ(self.cost, 0.0);
    PlanResult self4 = plan(g, 4, 4);
    EXPECT_EQ(self4.path, std::vector<int>{4});

    PlanResult r = plan(g, 0, 3);
    EXPECT_EQ(r.status, SearchStatus::kFound);
    EXPECT_EQ(r.path, (std::vector<int>{0, 1, 3}));
    EXPECT_DOUBLE_EQ(r.cost, 2.0);
  }
  EXPECT_EQ(dijkstra(GoalGraph(2), 0, 0).status, SearchStatus::kUnknownStart);
  EXPECT_STREQ(to_string(SearchStatus::kFound), "found");
  EXPECT_STREQ(to_string(SearchStatus::kUnreachable), "unreachable");
  EXPECT_STREQ(to_string(SearchStatus::kUnknownStart), "unknown_start");
  EXPECT_STREQ(to_string(SearchStatus::kUnknownGoal), "unknown_goal");
  EXPECT_STREQ(to_string(SearchStatus::kLimitReached), "limit_reached");
}

TEST(Search, PruneThenReplanAvoidsPrunedEdge) {
  GoalGraph g = diamond();
  ASSERT_EQ(astar(g, 0, 3).path, (std::vector<int>{0, 1, 3}));
  g.prune_edge(g.find_edge(1, 3));
  for (const PlanResult& r : {dijkstra(g, 0, 3), astar(g, 0, 3)}) {
    EXPECT_EQ(r.status, SearchStatus::kFound);
    EXPECT_EQ(r.path, (std::vector<int>{0, 2, 3}));
    EXPECT_DOUBLE_EQ(r.cost, 4.0);
  }
  std::vector<double> back = costs_to(g, 3);
  EXPECT_DOUBLE_EQ(back[0], 4.0);
  EXPECT_TRUE(std::isinf(back[1]));
  g.prune_edge(g.find_edge(0, 2));
  EXPECT_EQ(astar(g, 0, 3).status, SearchStatus::kUnreachable);
  EXPECT_EQ(dijkstra(g, 0, 3).status, SearchStatus::kUnreachable);
}

TEST(Search, MinEdgeCountHidesRareEdges) {
  GraphSettings s;
  s.min_edge_count = 2;
  GoalGraph g(2, s);
  std::vector<double> p = {0, 0};
  g.add_node({0}, p.data());
  g.add_node({1}, p.data());
  g.add_edge_observation({0}, {1}, 1);
  EXPECT_EQ(dijkstra(g, 0, 1).status, SearchStatus::kUnreachable);
  g.add_edge_observation({0}, {1}, 1);
  EXPECT_EQ(dijkstra(g, 0, 1).status, SearchStatus::kFound);
}

TEST(Search, CostsToBasics) {
  GoalGraph g = diamond();
  EXPECT_TRUE(costs_to(g, -1).empty());
  EXPECT_TRUE(costs_to(g, 5).empty());
  std::vector<double> back = costs_to(g, 3);
  ASSERT_EQ(back.size(), 5u);
  EXPECT_DOUBLE_EQ(back[0], 2.0);
  EXPECT_DOUBLE_EQ(back[1], 1.0);
  EXPECT_DOUBLE_EQ(back[2], 2.0);
  EXPECT_DOUBLE_EQ(back[3], 0.0);
  EXPECT_TRUE(std::isinf(back[4]));
}

TEST(Search, AStarOnEpisodeGraphWithUnitCosts) {
  // A 1-D corridor walked left to right: with unit costs and window 2 the best route hops two
  // cells at a time.
  GraphSettings s;
  s.window = 2;
  s.edge_cost = EdgeCost::kUnit;
  GoalGraph g(2, s);
  std::vector<CodeTuple> codes;
  std::vector<double> goals;
  for (int i = 0; i <= 10; ++i) {
    codes.push_back({i});
    goals.push_back(i);
    goals.push_back(0);
  }
  g.observe_episode(codes, goals.data());
  EXPECT_NEAR(g.heuristic_scale(), 0.5, 1e-9);  // unit cost over a 2-cell hop
  PlanResult d = dijkstra(g, 0, 10), a = astar(g, 0, 10);
  ASSERT_TRUE(d && a);
  EXPECT_DOUBLE_EQ(d.cost, 5.0);
  EXPECT_DOUBLE_EQ(a.cost, 5.0);
  EXPECT_EQ(a.path, (std::vector<int>{0, 2, 4, 6, 8, 10}));
  EXPECT_LT(a.expanded, d.expanded);
}

// SearchIndex gives exactly what search() on the graph gives: status, path, cost and expansions,
// for A* and Dijkstra, with pruned, rare and blocked edges and an expansion budget.
TEST(SearchIndex, MatchesSearchOnTheGraph) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  int compared = 0, found = 0;
  for (int trial = 0; trial < 150; ++trial) {
    GoalGraph g = random_graph(rng);
    SearchIndex index(g);
    ASSERT_TRUE(index.current(g));
    ASSERT_EQ(index.num_nodes(), g.num_nodes());
    EXPECT_EQ(index.heuristic_scale(), g.heuristic_scale());
    std::vector<char> blocked(g.num_edges());
    for (char& b : blocked) b = u(rng) < 0.1;
    const int n = g.num_nodes();
    for (int from = -1; from <= n; from += 3) {
      for (int to = 0; to < n; to += 2) {
        for (double scale : {0.0, index.heuristic_scale()}) {
          SearchLimits limits;
          if (u(rng) < 0.5) limits.blocked = &blocked;
          if (u(rng) < 0.2) limits.max_expansions = 1 + static_cast<int>(5 * u(rng));
          PlanResult a = search(g, from, to, scale, limits);
          PlanResult b = index.search(from, to, scale, limits);
          ASSERT_EQ(a.status, b.status);
          EXPECT_EQ(a.path, b.path);
          EXPECT_EQ(a.cost, b.cost);  // bit-identical
          EXPECT_EQ(a.expanded, b.expanded);
          ++compared;
          found += static_cast<bool>(a);
        }
      }
    }
  }
  EXPECT_GT(found, 100);
  EXPECT_GT(compared - found, 100);
}

TEST(SearchIndex, EveryChangeToTheGraphMakesItStale) {
  GoalGraph g(2);
  std::vector<double> p = {0, 0, 1, 0, 2, 0};
  g.observe_episode({{0}, {1}, {2}}, p.data());
  auto stale_after = [&](const char* what, auto change) {
    SCOPED_TRACE(what);
    SearchIndex index(g);
    EXPECT_TRUE(index.current(g));
    change();
    EXPECT_FALSE(index.current(g));
  };
  stale_after("observe_episode", [&] { g.observe_episode({{0}, {2}}, p.data()); });
  stale_after("add_node", [&] { g.add_node({3}, p.data()); });
  stale_after("add_edge_observation", [&] { g.add_edge_observation({3}, {0}, 1); });
  stale_after("set_edge_cost", [&] { g.set_edge_cost(0, 7); });
  stale_after("prune_edge", [&] { g.prune_edge(0); });
  stale_after("assigning a loaded graph", [&] { g = GoalGraph::from_json(g.to_json(), "g.json"); });
  stale_after("clear", [&] { g.clear(); });
  // a copy is current for an index of its source until either changes
  GoalGraph h = g;
  SearchIndex index(g);
  EXPECT_TRUE(index.current(h));
}

}  // namespace
}  // namespace dgrl
