// dgrl compare RUN_DIR... [--json]: one row per (task, protocol, trained agent, evaluated high
// level, training budget), seeds pooled. A run directory named twice counts once; two runs with
// the same seed in one row are pooled with a warning.
//
// What a run contributes:
//   - its own high level: final_eval.json when the run finished, else the latest metrics row
//     (marked "partial", with the step it reached);
//   - every RUN_DIR/eval_<high level>.json written by `dgrl eval RUN_DIR --high-level X`: the
//     same low level under another high level (the file records the step it evaluated), and
//     eval_<high level>@<protocol>.json from `--protocol P` (a stricter success threshold, say),
//     and eval_<high level>[@<protocol>]~<changes>.json from `dgrl eval RUN planner.KEY=V ...`
//     (the same policy under other planner settings: high level "graph~horizon=10", say).
// Columns: seeds (and whether they chose the config's settings: "test" seeds did not, "tuning"
// ones did, from each run's tuning_seeds); success rate mean and IQM, each with its 95%
// percentile-bootstrap interval over seeds (viz/stats.h, rliable's), and "k/n" seeds >= 0.8;
// env steps at which the evaluation success first reached 0.5 and 0.8 (mean over the seeds that
// did, "k/n" of them; from metrics.csv, so only for the run's own high level); path length over
// the OMPL geodesic for successful episodes; high-level wall time per step and per graph search;
// replans per episode; the share of episodes that ended upside down ("flipped": ant tasks; "-"
// where the env cannot flip or the evaluation predates the count).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "agent/settings.h"
#include "cli/commands.h"
#include "core/error.h"
#include "core/fs.h"
#include "viz/plot.h"
#include "viz/stats.h"

namespace dgrl::cli {

namespace {

using json = nlohmann::json;

struct Point {
  double success = 0, path_ratio = 0, decision_ms = 0, search_ms = 0, replans = 0;
  double ret = NAN;  // mean return of the evaluation (absent from older files and partial rows)
  double flipped = NAN;  // share of episodes ended upside down; NaN: the env cannot flip
  long long step = 0;
  bool partial = false;
  double reach05 = NAN, reach08 = NAN;  // own high level only
  std::string geometry;                 // as the evaluation file records it (empty: the run's)
};

struct Row {
  std::string env, protocol, agent, high_level, geometry;
  std::map<std::string, int> roles;  // seed_role() of each run: tuning | test | unknown
  long long budget = 0;  // train.total_steps of the row's runs
  std::vector<Point> seeds;
  std::map<long long, std::string> dir_of_seed;  // which run gave each seed
};

// "DGRL+TD3 [trained: graph]": the learner, the bottleneck and the high level it was trained
// with
std::string agent_label(const RunConfig& c) {
  const bool learned = c.high_level == HighLevelKind::kLearned,
             graph = c.high_level == HighLevelKind::kGraph;
  // "TD3", or for HRAC's learned high level "HRAC" (its manager over whichever learner)
  std::string name =
      std::string(c.low.bottleneck ? "DGRL+" : "") +
      (learned ? high_level_display(c.high_level) : enum_display(low_level_algos(), c.low.algo));
  // a low level trained on nearer HER goals is another learner, never pooled with HER's own
  if (c.replay.her_future_steps > 0 && c.replay.her_strategy == HerStrategy::kFuture)
    name += " (HER future <= " + std::to_string(c.replay.her_future_steps) + ")";
  // HRAC's controller always learns from its subgoals; for the graph planner it is a variant
  if (c.replay.goal_source == GoalSource::kSubgoal && !learned) name += " (subgoal replay)";
  // HRAC's controller input (goal relative to x, y, no x, y) is another low level, as above
  if (c.low.relative_goal) name += " (relative goal)";
  // another number of code groups (the seed's ablation over G) is another agent, never pooled
  // as seeds; the shipped configs all keep the default G = 2
  if (c.low.bottleneck && c.low.vq.groups != VQSettings{}.groups)
    name += " (G=" + std::to_string(c.low.vq.groups) + ")";
  // training-time variants of the graph planner are different agents, never pooled as seeds
  std::string trained = high_level_name(c.high_level);
  // planner rules that also shape what the low level sees in training
  if (graph && c.planner.reach_radius > 0) trained += "+reach-radius";
  // how far ahead its waypoints lay in training (the Ant configs' 20, say, against the default)
  if (graph && c.planner.horizon != PlannerSettings{}.horizon) {
    char h[32];
    std::snprintf(h, sizeof h, "+horizon=%g", c.planner.horizon);
    trained += h;
  }
  return name + " [trained: " + trained + "]";
}

double first_reach(const Series& s, double level) {
  for (size_t i = 0; i < s.x.size(); ++i)
    if (s.y[i] >= level) return s.x[i];
  return NAN;
}

Point from_eval_json(const std::string& path) {
  json j;
  try {
    j = json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw Error(path + ": not a dgrl evaluation file (" + std::string(e.what()) + ")");
  }
  Point p;
  p.success = j.value("success_rate", 0.0);
  if (j.contains("mean_return")) p.ret = j.value("mean_return", 0.0);
  p.path_ratio = j.value("path_ratio", 0.0);
  p.decision_ms = j.value("decision_ms_per_step", 0.0);
  p.search_ms = j.value("search_ms_per_decision", 0.0);
  p.replans = j.value("replans_per_episode", 0.0);
  if (j.contains("flipped_rate")) p.flipped = j.value("flipped_rate", 0.0);
  p.step = j.value("step", 0LL);
  p.geometry = j.value("geometry", std::string());
  return p;
}

std::string fmt_ci(double x, double lo, double hi, int n) {
  char b[96];
  if (n >= 2)
    std::snprintf(b, sizeof b, "%.2f [%.2f, %.2f]", x, lo, hi);
  else
    std::snprintf(b, sizeof b, "%.2f", x);
  return b;
}

// "3 test", "2 tuning + 1 test": which seeds of a row chose the settings
std::string fmt_roles(const std::map<std::string, int>& roles) {
  std::string s;
  for (const auto& [role, k] : roles) s += (s.empty() ? "" : " + ") + std::to_string(k) + " " + role;
  return s;
}

json nullable(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

std::string fmt_reach(const std::vector<Point>& seeds, bool use08) {
  std::vector<double> v;
  for (const Point& p : seeds)
    if (double r = use08 ? p.reach08 : p.reach05; std::isfinite(r)) v.push_back(r);
  char b[64];
  if (v.empty()) {
    std::snprintf(b, sizeof b, "- (0/%zu)", seeds.size());
    return b;
  }
  double s = 0;
  for (double x : v) s += x;
  std::snprintf(b, sizeof b, "%.0fk (%zu/%zu)", s / v.size() / 1000, v.size(), seeds.size());
  return b;
}

// the seeds' success rates, the smallest step any of them reached, and whether one is unfinished
struct Pooled {
  std::vector<double> success;
  long long min_step = -1;
  bool partial = false;
};
Pooled pooled(const std::vector<Point>& seeds) {
  Pooled out;
  for (const Point& p : seeds) {
    out.success.push_back(p.success);
    out.min_step = out.min_step < 0 ? p.step : std::min(out.min_step, p.step);
    out.partial = out.partial || p.partial;
  }
  return out;
}

double mean_of(const std::vector<Point>& seeds, double Point::*f) {
  double s = 0;
  for (const Point& p : seeds) s += p.*f;
  return seeds.empty() ? 0 : s / seeds.size();
}

// the mean over the seeds whose evaluation counted flips (written since dgrl counts them); NaN
// when none did
double flipped_of(const std::vector<Point>& seeds) {
  double s = 0;
  int n = 0;
  for (const Point& p : seeds)
    if (std::isfinite(p.flipped)) {
      s += p.flipped;
      ++n;
    }
  return n ? s / n : NAN;
}

// per-seed mean returns (null where a seed's evaluation did not record one): AntGather's measure
json returns_of(const std::vector<Point>& seeds) {
  json a = json::array();
  for (const Point& p : seeds) a.push_back(std::isfinite(p.ret) ? json(p.ret) : json(nullptr));
  return a;
}

}  // namespace

int compare(const std::vector<std::string>& run_dirs, bool as_json) {
  if (run_dirs.empty()) throw Error("dgrl compare: name at least one run directory");
  std::map<std::string, Row> rows;
  std::set<std::string> seen;
  for (const std::string& dir : run_dirs) {
    std::error_code ec;
    const auto canonical = std::filesystem::weakly_canonical(dir, ec);
    if (!seen.insert(ec ? dir : canonical.string()).second) continue;
    const std::string cfg_path = dir + "/config.yaml";
    if (!file_exists(cfg_path))
      throw Error(dir + ": not a run directory (no config.yaml; create one with `dgrl train`)");
    RunConfig c = load_config(cfg_path, {});
    const std::string metrics = dir + "/metrics.csv";
    Series curve;
    if (file_exists(metrics))
      curve = read_metric_csv(read_file(metrics), "step", "eval/success_rate", metrics);
    auto add = [&](const std::string& hl, Point p, std::string protocol) {
      if (protocol.empty()) protocol = c.env_protocol.empty() ? "default" : c.env_protocol;
      // runs trained for another number of steps (a 500k run beside a 1M one) are another
      // experiment, never pooled as seeds; the "at step" column tells the rows apart
      const std::string key = c.env + "|" + protocol + "|" + agent_label(c) + "|" + hl + "|" +
                              std::to_string(c.train.total_steps);
      Row& r = rows[key];
      r.budget = c.train.total_steps;
      // the same seed twice (a run given twice, or a copy) would count as two seeds
      auto [at, fresh] = r.dir_of_seed.emplace(c.seed, dir);
      if (!fresh && at->second != dir)
        std::fprintf(stderr,
                     "dgrl compare: warning: %s and %s are both seed %lld of %s (%s); they are "
                     "pooled as two seeds\n",
                     at->second.c_str(), dir.c_str(), c.seed, agent_label(c).c_str(), hl.c_str());
      r.env = c.env;
      r.protocol = protocol;
      r.agent = agent_label(c);
      r.high_level = hl;
      if (fresh) ++r.roles[seed_role(c)];
      r.geometry = hl.rfind("graph", 0) != 0 ? "-"
                   : p.geometry.empty()      ? enum_name(geometry_mode_names(), c.planner.geometry)
                                             : p.geometry;
      r.seeds.push_back(p);
    };
    // the run's own high level
    Point own;
    if (file_exists(dir + "/final_eval.json")) {
      own = from_eval_json(dir + "/final_eval.json");
      own.step = c.train.total_steps;
    } else if (!curve.x.empty()) {
      own.success = curve.y.back();
      own.step = static_cast<long long>(curve.x.back());
      own.partial = true;
    } else {
      throw Error(dir + ": no evaluation yet (metrics.csv has no rows); train it longer");
    }
    own.reach05 = first_reach(curve, 0.5);
    own.reach08 = first_reach(curve, 0.8);
    add(high_level_name(c.high_level), own, "");
    // the same low level under other high levels or protocols (dgrl eval --high-level,
    // --protocol): eval_<hl>.json and eval_<hl>@<protocol>.json
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
      const std::string f = e.path().filename().string();
      if (f.rfind("eval_", 0) == 0 && f.size() > 10 && f.substr(f.size() - 5) == ".json")
        files.push_back(f);
    }
    std::sort(files.begin(), files.end());
    for (const std::string& f : files) {
      std::string stem = f.substr(5, f.size() - 10), protocol;
      // +seed<S>, +adapt, +stochastic / +deterministic (dgrl eval's variants) label the row
      std::string variant;
      if (size_t v = stem.find('+'); v != std::string::npos) {
        variant = stem.substr(v);
        stem = stem.substr(0, v);
      }
      if (size_t at = stem.find('@'); at != std::string::npos) {
        protocol = stem.substr(at + 1);
        stem = stem.substr(0, at);
      }
      // eval_<hl>[@<protocol>][~<planner changes>].json: `dgrl eval RUN planner.KEY=V ...`
      std::string changes;
      if (size_t t = protocol.empty() ? stem.find('~') : protocol.find('~');
          t != std::string::npos) {
        std::string& s = protocol.empty() ? stem : protocol;
        changes = s.substr(t);
        s = s.substr(0, t);
      }
      HighLevelKind kind;
      if (!find_enum(high_level_kinds(), stem, &kind)) continue;
      if (kind == c.high_level && protocol.empty() && changes.empty() && variant.empty())
        continue;  // the run's own, counted above
      add(stem + changes + variant, from_eval_json(dir + "/" + f), protocol);
    }
  }

  json out = json::array();
  for (const auto& [key, r] : rows) {
    const Pooled pool = pooled(r.seeds);
    const std::vector<double>& succ = pool.success;
    const long long min_step = pool.min_step;
    const bool partial = pool.partial;
    const SeedStats m = seed_stats(succ, 0.8);
    const double flip = flipped_of(r.seeds);
    auto reach = [&](bool use08) {
      json a = json::array();
      for (const Point& p : r.seeds) {
        double v = use08 ? p.reach08 : p.reach05;
        a.push_back(std::isfinite(v) ? json(v) : json(nullptr));
      }
      return a;
    };
    json per_seed = json::array();
    for (double s : succ) per_seed.push_back(s);
    out.push_back({{"env", r.env},
                   {"protocol", r.protocol},
                   {"agent", r.agent},
                   {"high_level", r.high_level},
                   {"geometry", r.geometry},
                   {"seeds", r.seeds.size()},
                   {"seed_roles", r.roles},
                   {"success_rate", per_seed},
                   {"success_mean", m.mean},
                   {"success_ci95", {nullable(m.mean_lo), nullable(m.mean_hi)}},
                   {"success_iqm", m.iqm},
                   {"success_iqm_ci95", {nullable(m.iqm_lo), nullable(m.iqm_hi)}},
                   {"seeds_at_least_0.8", m.at_least},
                   {"return", returns_of(r.seeds)},
                   {"interval", "95% percentile bootstrap over seeds, 2000 resamples"},
                   {"steps_to_0.5", reach(false)},
                   {"steps_to_0.8", reach(true)},
                   {"path_ratio", mean_of(r.seeds, &Point::path_ratio)},
                   {"decision_ms_per_step", mean_of(r.seeds, &Point::decision_ms)},
                   {"search_ms_per_decision", mean_of(r.seeds, &Point::search_ms)},
                   {"replans_per_episode", mean_of(r.seeds, &Point::replans)},
                   {"flipped_rate", std::isfinite(flip) ? json(flip) : json(nullptr)},
                   {"min_step", min_step},
                   {"total_steps", r.budget},
                   {"partial", partial}});
  }
  if (as_json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  // the agent and high-level columns as wide as their longest entry, so the columns line up
  int wa = 34, wh = 8;
  for (const auto& [key, r] : rows) {
    wa = std::max(wa, static_cast<int>(r.agent.size()));
    wh = std::max(wh, static_cast<int>(r.high_level.size()));
  }
  std::printf(
      "%-16s %-8s %-*s %-*s %-6s %-16s %-18s %-18s %-6s %-12s %-12s %6s %8s %8s %7s %7s %s\n",
      "task", "protocol", wa, "agent", wh, "eval HL", "geom", "seeds", "success mean", "IQM",
      ">=0.8", "to 0.5", "to 0.8", "path/", "HL ms/", "search", "replans", "flipped", "at step");
  std::printf(
      "%-16s %-8s %-*s %-*s %-6s %-16s %-18s %-18s %-6s %-12s %-12s %6s %8s %8s %7s %7s\n", "",
      "", wa, "", wh, "", "", "", "[95% CI]", "[95% CI]", "", "", "", "geod.", "step", "ms", "/ep",
      "");
  for (const auto& [key, r] : rows) {
    const Pooled pool = pooled(r.seeds);
    const std::vector<double>& succ = pool.success;
    const long long min_step = pool.min_step;
    const bool partial = pool.partial;
    double pr = mean_of(r.seeds, &Point::path_ratio);
    char ratio[16];
    if (pr > 0)
      std::snprintf(ratio, sizeof ratio, "%.2f", pr);
    else
      std::snprintf(ratio, sizeof ratio, "-");
    char flip[16];
    if (double f = flipped_of(r.seeds); std::isfinite(f))
      std::snprintf(flip, sizeof flip, "%.2f", f);
    else
      std::snprintf(flip, sizeof flip, "-");
    const SeedStats m = seed_stats(succ, 0.8);
    const int n = static_cast<int>(succ.size());
    const std::string k = std::to_string(m.at_least) + "/" + std::to_string(n);
    std::printf(
        "%-16s %-8s %-*s %-*s %-6s %-16s %-18s %-18s %-6s %-12s %-12s %6s %8.3f %8.3f %7.2f %7s "
        "%lld%s\n",
        r.env.c_str(), r.protocol.c_str(), wa, r.agent.c_str(), wh, r.high_level.c_str(),
        r.geometry.c_str(), fmt_roles(r.roles).c_str(),
        fmt_ci(m.mean, m.mean_lo, m.mean_hi, n).c_str(), fmt_ci(m.iqm, m.iqm_lo, m.iqm_hi, n).c_str(),
        k.c_str(),
        fmt_reach(r.seeds, false).c_str(), fmt_reach(r.seeds, true).c_str(), ratio,
        mean_of(r.seeds, &Point::decision_ms), mean_of(r.seeds, &Point::search_ms),
        mean_of(r.seeds, &Point::replans), flip, min_step, partial ? " (partial)" : "");
  }
  std::printf(
      "success: each seed's final evaluation (or its latest, partial); mean and IQM over seeds "
      "with 95%% percentile-bootstrap intervals (2000 resamples, inside [0, 1]); >=0.8: seeds at "
      "or above 0.8; seeds: test = not among the config's tuning_seeds\n");
  return 0;
}

}  // namespace dgrl::cli
