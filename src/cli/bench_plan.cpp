// dgrl bench plan: planner cost. A* and Dijkstra on goal graphs of 10^2 .. 10^4 nodes laid over a
// task's maze (nodes at random free points, edges to the nearest neighbours whose segment is
// free, cost = length), and FCL geometry checks per second (disc and capsule sweep) on the same
// maze, plus OMPL queries per second between random free points. Each graph is searched both
// directly (search()) and through the SearchIndex the planner uses; `--graph FILE` adds real goal
// graphs (a run's graph.json) to the synthetic ones.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/error.h"
#include "core/fs.h"
#include "core/rng.h"
#include "envs/registry.h"
#include "graph/search.h"
#include "planning/geometry.h"
#include "planning/motion_planner.h"

namespace dgrl::cli {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::array<double, 2> free_point(const Geometry& g, Rng& rng) {
  const Rect b = g.bounds();
  for (;;) {
    double x = rng.uniform(b.x_min, b.x_max), y = rng.uniform(b.y_min, b.y_max);
    if (g.free(x, y)) return {x, y};
  }
}

// `queries` random node pairs of g: A* and Dijkstra on the graph and on its SearchIndex, whose
// results must agree exactly.
nlohmann::json search_row(const GoalGraph& g, int queries, Rng& rng) {
  const int n = g.num_nodes();
  auto s0 = Clock::now();
  const double scale = g.heuristic_scale();
  const double t_scale = since(s0);
  s0 = Clock::now();
  SearchIndex index(g);
  const double t_index = since(s0);
  double t_astar = 0, t_dijkstra = 0, t_index_astar = 0, t_index_dijkstra = 0;
  long long e_astar = 0, e_dijkstra = 0;
  int found = 0;
  for (int q = 0; q < queries; ++q) {
    int a = static_cast<int>(rng.index(n)), c = static_cast<int>(rng.index(n));
    s0 = Clock::now();
    PlanResult ra = search(g, a, c, scale, {});
    t_astar += since(s0);
    s0 = Clock::now();
    PlanResult rd = search(g, a, c, 0, {});
    t_dijkstra += since(s0);
    s0 = Clock::now();
    PlanResult ia = index.search(a, c, scale, {});
    t_index_astar += since(s0);
    s0 = Clock::now();
    PlanResult id = index.search(a, c, 0, {});
    t_index_dijkstra += since(s0);
    if (ia.path != ra.path || ia.expanded != ra.expanded || id.path != rd.path ||
        id.expanded != rd.expanded)
      throw Error("bench plan: SearchIndex and search() disagree on the query " +
                  std::to_string(a) + " -> " + std::to_string(c) + " (a bug; please report it)");
    e_astar += ra.expanded;
    e_dijkstra += rd.expanded;
    found += static_cast<bool>(ra);
  }
  return {{"nodes", n},
          {"edges", g.num_edges()},
          {"astar_ms", 1e3 * t_astar / queries},
          {"dijkstra_ms", 1e3 * t_dijkstra / queries},
          {"heuristic_scale_ms", 1e3 * t_scale},
          {"index_build_ms", 1e3 * t_index},
          {"index_astar_ms", 1e3 * t_index_astar / queries},
          {"index_dijkstra_ms", 1e3 * t_index_dijkstra / queries},
          {"astar_expanded", static_cast<double>(e_astar) / queries},
          {"dijkstra_expanded", static_cast<double>(e_dijkstra) / queries},
          {"found", found}};
}

}  // namespace

int bench_plan(const std::string& env_name, const std::vector<int>& sizes,
               const std::vector<std::string>& graphs, int queries, bool json) {
  if (queries < 1) throw Error("command line: --queries must be >= 1");
  for (int n : sizes)
    if (n < 2) throw Error("command line: --nodes sizes must be >= 2");
  auto env = make_env(env_name);
  if (!env->maze()) throw Error("env " + env_name + ": has no maze to plan in");
  auto geom = maze_geometry(*env->maze(), 0.1);
  Rng rng(0);
  nlohmann::json j = {{"env", env_name}, {"queries", queries}};

  // geometry checks per second
  std::vector<std::array<double, 2>> pts(4096);
  const Rect b = geom->bounds();
  for (auto& p : pts) p = {rng.uniform(b.x_min, b.x_max), rng.uniform(b.y_min, b.y_max)};
  const int checks = 200000;
  auto t0 = Clock::now();
  int hits = 0;
  for (int i = 0; i < checks; ++i) hits += geom->free(pts[i % 4096][0], pts[i % 4096][1]);
  j["disc_checks_per_s"] = checks / since(t0);
  t0 = Clock::now();
  for (int i = 0; i < checks; ++i) {
    const auto &a = pts[i % 4096], &c = pts[(i * 7 + 1) % 4096];
    hits += geom->motion_free(a[0], a[1], c[0], c[1]);
  }
  j["sweep_checks_per_s"] = checks / since(t0);
  (void)hits;
  MotionSettings ms;
  ms.time_limit = 0.1;
  set_motion_seed(1);
  int exact = 0;
  const int motions = 50;
  t0 = Clock::now();
  for (int i = 0; i < motions; ++i)
    exact +=
        static_cast<bool>(plan_motion(*geom, free_point(*geom, rng), free_point(*geom, rng), ms));
  j["ompl_queries_per_s"] = motions / since(t0);
  j["ompl_exact"] = exact;
  j["ompl_queries"] = motions;

  nlohmann::json rows = nlohmann::json::array();
  for (int n : sizes) {
    GoalGraph g(2);
    std::vector<std::array<double, 2>> p(n);
    for (int i = 0; i < n; ++i) {
      p[i] = free_point(*geom, rng);
      g.add_node({i}, p[i].data());
    }
    // k nearest neighbours (k = 8) with a free segment, both directions
    for (int i = 0; i < n; ++i) {
      std::vector<std::pair<double, int>> d;
      for (int k = 0; k < n; ++k)
        if (k != i) d.push_back({std::hypot(p[k][0] - p[i][0], p[k][1] - p[i][1]), k});
      std::partial_sort(d.begin(), d.begin() + std::min<size_t>(8, d.size()), d.end());
      for (size_t m = 0; m < std::min<size_t>(8, d.size()); ++m) {
        const int k = d[m].second;
        if (geom->motion_free(p[i][0], p[i][1], p[k][0], p[k][1]))
          g.add_edge_observation({i}, {k}, std::max(1, static_cast<int>(std::lround(d[m].first))));
      }
    }
    rows.push_back(search_row(g, queries, rng));
  }
  for (const std::string& file : graphs) {
    GoalGraph g = GoalGraph::from_json(read_file(file), file);
    if (g.num_nodes() < 2)
      throw Error(file + ": the graph has fewer than 2 nodes to search between");
    nlohmann::json row = search_row(g, queries, rng);
    row["graph"] = file;
    rows.push_back(row);
  }
  j["search"] = rows;
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf(
        "%s: disc checks %.0f/s, capsule sweeps %.0f/s, OMPL RRT-Connect %.0f queries/s "
        "(%d/%d exact)\n",
        env_name.c_str(), j["disc_checks_per_s"].get<double>(),
        j["sweep_checks_per_s"].get<double>(), j["ompl_queries_per_s"].get<double>(), exact,
        motions);
    for (const auto& r : rows) {
      std::printf(
          "  %6d nodes %8d edges: A* %.3f ms (%.0f expanded), Dijkstra %.3f ms (%.0f); "
          "indexed A* %.3f ms, Dijkstra %.3f ms (index built in %.1f ms, heuristic scale %.1f "
          "ms)%s%s\n",
          r["nodes"].get<int>(), r["edges"].get<int>(), r["astar_ms"].get<double>(),
          r["astar_expanded"].get<double>(), r["dijkstra_ms"].get<double>(),
          r["dijkstra_expanded"].get<double>(), r["index_astar_ms"].get<double>(),
          r["index_dijkstra_ms"].get<double>(), r["index_build_ms"].get<double>(),
          r["heuristic_scale_ms"].get<double>(), r.contains("graph") ? " " : "",
          r.contains("graph") ? r["graph"].get<std::string>().c_str() : "");
    }
  }
  return 0;
}

}  // namespace dgrl::cli
