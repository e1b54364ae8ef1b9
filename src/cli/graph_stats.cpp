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

#include "agent/factorization_demo.h"
#include "agent/settings.h"
#include "agent/trainer.h"
#include "commands.h"
#include "core/build_info.h"
#include "core/error.h"
#include "core/fs.h"
#include "core/goal_env.h"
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

// Which goal coordinate each code group follows: per group, the codes its grid points use and
// the normalized mutual information of its code with the point's grid column (x) and row (y),
// as `dgrl graph codes` reports for grid tasks. A group that follows x alone and another that
// follows y alone is the factorial split the seed's Theorem 1 leans on.
nlohmann::json group_factors(const std::vector<CodeTuple>& codes, const std::vector<int>& col_of,
                             const std::vector<int>& row_of) {
  nlohmann::json groups = nlohmann::json::array();
  const size_t n_groups = codes.empty() ? 0 : codes[0].size();
  for (size_t k = 0; k < n_groups; ++k) {
    std::vector<int64_t> group(codes.size());
    for (size_t i = 0; i < codes.size(); ++i) group[i] = codes[i][k];
    const std::set<int64_t> used(group.begin(), group.end());
    groups.push_back({{"group", k},
                      {"codes_used", used.size()},
                      {"nmi_x", normalized_mutual_information(group, col_of)},
                      {"nmi_y", normalized_mutual_information(group, row_of)}});
  }
  return groups;
}

// What the codes do with goals from the env's held-out regions (EnvSpec::held_out_goals, which
// training never targets): each held-out grid point's code tuple is one that goals outside the
// regions also get (the goal collapses onto a trained region: phi o q), a new tuple whose every
// group code is also used outside (composed from trained factors), or a tuple with a group code
// used only inside.
// Beside that, how far each side's points decode from themselves (decode(encode(g)) - g): a new
// tuple the decoder never saw may decode far from its goal.
nlohmann::json held_out_codes(const std::vector<CodeTuple>& codes,
                              const std::vector<char>& held_out, const std::vector<double>& dist) {
  std::set<CodeTuple> outside;
  std::vector<std::set<int64_t>> outside_group;
  for (size_t i = 0; i < codes.size(); ++i) {
    if (held_out[i]) continue;
    outside.insert(codes[i]);
    if (outside_group.size() < codes[i].size()) outside_group.resize(codes[i].size());
    for (size_t k = 0; k < codes[i].size(); ++k) outside_group[k].insert(codes[i][k]);
  }
  long long points = 0, shared = 0, composed = 0, unseen = 0;
  double dist_inside = 0, dist_outside = 0;
  std::set<CodeTuple> inside;
  for (size_t i = 0; i < codes.size(); ++i) {
    if (!held_out[i]) {
      dist_outside += dist[i];
      continue;
    }
    ++points;
    dist_inside += dist[i];
    inside.insert(codes[i]);
    if (outside.count(codes[i])) {
      ++shared;
      continue;
    }
    bool all_seen = outside_group.size() == codes[i].size();
    for (size_t k = 0; all_seen && k < codes[i].size(); ++k)
      all_seen = outside_group[k].count(codes[i][k]) > 0;
    ++(all_seen ? composed : unseen);
  }
  return {{"points", points},
          {"distinct_codes", inside.size()},
          {"shared_with_outside", shared},
          {"composed_from_outside_codes", composed},
          {"with_codes_only_inside", unseen},
          {"mean_decoding_distance", points ? dist_inside / points : 0.0},
          {"mean_decoding_distance_outside",
           codes.size() > static_cast<size_t>(points)
               ? dist_outside / static_cast<double>(codes.size() - points)
               : 0.0}};
}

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
  std::vector<CodeTuple> point_codes;
  std::vector<int> col_of, row_of;  // the point's grid column (x) and row (y)
  std::vector<char> held_out;       // the point lies in one of spec.held_out_goals
  int row = 0;
  for (double y = b.y_min + spacing / 2; y < b.y_max; y += spacing, ++row) {
    int col = 0;
    for (double x = b.x_min + spacing / 2; x < b.x_max; x += spacing, ++col) {
      if (maze && !maze->point_free(x, y)) continue;
      const double g[2] = {x, y};
      const CodeTuple code = t.quantizer().encode(g);
      const Vec p = t.quantizer().decode(code);
      codes.insert(code);
      dist.push_back(std::hypot(p[0] - x, p[1] - y));
      where.push_back({x, y});
      point_codes.push_back(code);
      col_of.push_back(col);
      row_of.push_back(row);
      held_out.push_back(is_held_out(spec, g));
    }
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
  nlohmann::json out = {{"spacing", spacing},
          {"space", maze ? "maze free space" : "goal box"},
          {"points", dist.size()},
          {"distinct_codes", codes.size()},
          {"mean", mean},
          {"median", pct(0.5)},
          {"p90", pct(0.9)},
          {"max", dist[worst]},
          {"max_at", {where[worst][0], where[worst][1]}}};
  out["groups"] = group_factors(point_codes, col_of, row_of);
  if (!spec.held_out_goals.empty()) out["held_out"] = held_out_codes(point_codes, held_out, dist);
  return out;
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
      for (const auto& grp : gg["groups"])
        std::printf("  group %zu: %zu codes on the grid; determines %.2f of x, %.2f of y "
                    "(normalized mutual information with the grid column and row)\n",
                    grp["group"].get<size_t>(), grp["codes_used"].get<size_t>(),
                    grp["nmi_x"].get<double>(), grp["nmi_y"].get<double>());
      if (gg.contains("held_out")) {
        const auto& h = gg["held_out"];
        std::printf("  held-out goals: %lld grid points, %zu distinct codes; of the points, %lld "
                    "share a code with goals outside (phi o q), %lld get a new tuple of codes "
                    "used outside, %lld a code used only inside; they decode %.3f from "
                    "themselves on average (goals outside: %.3f)\n",
                    h["points"].get<long long>(), h["distinct_codes"].get<size_t>(),
                    h["shared_with_outside"].get<long long>(),
                    h["composed_from_outside_codes"].get<long long>(),
                    h["with_codes_only_inside"].get<long long>(),
                    h["mean_decoding_distance"].get<double>(),
                    h["mean_decoding_distance_outside"].get<double>());
      }
    }
  }
  return 0;
}

}  // namespace dgrl::cli
