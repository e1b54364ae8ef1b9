// dgrl graph stats: a run's goal graph and codebook in numbers, the code of a goal and the
// precision of the codes over a grid of the maze's free space.
#include <ATen/Parallel.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>

#include "agent/settings.h"
#include "agent/trainer.h"
#include "commands.h"
#include "core/build_info.h"
#include "core/error.h"
#include "core/fs.h"
#include "core/maze_spec.h"
#include "demo_command.h"
#include "envs/registry.h"
#include "graph/search.h"
#include "learning/low_level.h"
#include "learning/td3_agent.h"
#include "learning/threads.h"
#include "render_command.h"
#include "tuning/blas.h"
#include "tuning/heap.h"
#include "tuning/machine.h"

namespace dgrl::cli {
namespace {

// --goal-grid: how precisely the codes cover the task's goal space, i.e. decode(encode(g)) - g
// over a grid of goals (the maze's free space, or the env's goal box without a maze), with the
// number of distinct codes that cover it. One goal (--goal) says little about a code's
// precision elsewhere; the ablation over G compares this spread.
nlohmann::json goal_grid_stats(const Trainer& t, double spacing) {
  const EnvSpec& spec = t.env().spec();
  if (spec.goal_dim != 2)
    throw Error("graph stats --goal-grid: the env's goals are " + std::to_string(spec.goal_dim) +
                "-d; the grid covers 2-d goals only (use --goal X,Y,...)");
  if (!(spacing > 0) || !std::isfinite(spacing))
    throw Error("graph stats --goal-grid: spacing must be a positive number of goal units");
  const MazeSpec* maze = t.env().maze();
  Rect b = maze ? maze->bounds()
                : Rect{spec.goal_low[0], spec.goal_low[1], spec.goal_high[0], spec.goal_high[1]};
  const double nx = (b.x_max - b.x_min) / spacing, ny = (b.y_max - b.y_min) / spacing;
  if (nx * ny > 1e6)
    throw Error("graph stats --goal-grid: spacing " + std::to_string(spacing) + " makes " +
                std::to_string(static_cast<long long>(nx * ny)) +
                " grid points; pass a larger spacing (at most 1e6 points)");
  std::vector<double> dist;
  std::vector<std::array<double, 2>> where;
  std::set<CodeTuple> codes;
  for (double y = b.y_min + spacing / 2; y < b.y_max; y += spacing)
    for (double x = b.x_min + spacing / 2; x < b.x_max; x += spacing) {
      if (maze && !maze->point_free(x, y)) continue;
      const double g[2] = {x, y};
      const CodeTuple code = t.quantizer().encode(g);
      const Vec p = t.quantizer().decode(code);
      codes.insert(code);
      dist.push_back(std::hypot(p[0] - x, p[1] - y));
      where.push_back({x, y});
    }
  if (dist.empty())
    throw Error("graph stats --goal-grid: no free grid point at spacing " +
                std::to_string(spacing) + "; pass a smaller spacing");
  const size_t worst = std::max_element(dist.begin(), dist.end()) - dist.begin();
  std::vector<double> sorted = dist;
  std::sort(sorted.begin(), sorted.end());
  const auto pct = [&](double q) {
    return sorted[std::min(sorted.size() - 1, static_cast<size_t>(q * (sorted.size() - 1) + 0.5))];
  };
  double mean = 0;
  for (double d : dist) mean += d / dist.size();
  return {{"spacing", spacing},
          {"space", maze ? "maze free space" : "goal box"},
          {"points", dist.size()},
          {"distinct_codes", codes.size()},
          {"mean", mean},
          {"median", pct(0.5)},
          {"p90", pct(0.9)},
          {"max", dist[worst]},
          {"max_at", {where[worst][0], where[worst][1]}}};
}

}  // namespace

int cmd_graph_stats(const std::string& dir, bool json, const std::vector<double>& goal,
                    double grid) {
  auto t = Trainer::open(dir);
  const GoalGraph& g = t->graph();
  VQStats vs = t->quantizer().stats();
  int usable = 0;
  for (int e = 0; e < g.num_edges(); ++e) usable += g.usable(e);
  nlohmann::json j = {{"nodes", g.num_nodes()},
                      {"edges", g.num_edges()},
                      {"usable_edges", usable},
                      {"components", g.connected_components()},
                      {"step", t->steps()},
                      {"codebook",
                       {{"groups", t->quantizer().settings().groups},
                        {"codes_per_group", t->quantizer().settings().codes},
                        {"used_codes", vs.used_codes},
                        {"perplexity", vs.perplexity}}}};
  // --goal: the code a goal quantizes to and that code's decoded prototype, i.e. the goal a DGRL
  // low level actually sees (its precision near a task's goal bounds a strict success threshold)
  if (!goal.empty()) {
    const int gd = t->env().spec().goal_dim;
    if (static_cast<int>(goal.size()) != gd)
      throw Error("graph stats --goal: " + std::to_string(goal.size()) + " values for a " +
                  std::to_string(gd) + "-d goal; pass " + std::to_string(gd) +
                  " comma-separated values");
    const CodeTuple code = t->quantizer().encode(goal.data());
    const Vec proto = t->quantizer().decode(code);
    double d2 = 0;
    for (int k = 0; k < gd; ++k) d2 += (proto[k] - goal[k]) * (proto[k] - goal[k]);
    j["goal"] = {{"goal", goal}, {"code", code}, {"prototype", proto}, {"distance", std::sqrt(d2)}};
  }
  if (grid != 0) j["goal_grid"] = goal_grid_stats(*t, grid);
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("nodes %d  edges %d (usable %d)  components %d  at step %lld\n", g.num_nodes(),
                g.num_edges(), usable, g.connected_components(), t->steps());
    for (size_t k = 0; k < vs.used_codes.size(); ++k)
      std::printf("group %zu: %d/%d codes used, perplexity %.2f\n", k, vs.used_codes[k],
                  t->quantizer().settings().codes, vs.perplexity[k]);
    if (j.contains("goal"))
      std::printf("goal %s -> code %s -> prototype %s (distance %.3f)\n",
                  j["goal"]["goal"].dump().c_str(), j["goal"]["code"].dump().c_str(),
                  j["goal"]["prototype"].dump().c_str(), j["goal"]["distance"].get<double>());
    if (j.contains("goal_grid")) {
      const auto& gg = j["goal_grid"];
      std::printf(
          "goal grid: %zu points of the %s, spacing %g -> %zu distinct codes; decoding distance "
          "mean %.3f median %.3f p90 %.3f max %.3f at %s\n",
          gg["points"].get<size_t>(), gg["space"].get<std::string>().c_str(),
          gg["spacing"].get<double>(), gg["distinct_codes"].get<size_t>(), gg["mean"].get<double>(),
          gg["median"].get<double>(), gg["p90"].get<double>(), gg["max"].get<double>(),
          gg["max_at"].dump().c_str());
    }
  }
  return 0;
}

}  // namespace dgrl::cli
