// dgrl sweep: seeds x config overrides, run N at a time as child `dgrl train` processes, each in
// its own run directory, resumable, then aggregated into one table and one plot.
//
// SWEEP.yaml (paths relative to the current directory):
//   config: configs/pointmaze_u.yaml   # base config
//   out: runs/sweep_u                  # each run goes to OUT/<name>, its log to OUT/<name>.log
//   seeds: [0, 1, 2]
//   overrides: [total_steps=40000]     # optional, for every run
//   grid:                              # optional: the runs are the product of these lists
//     high_level: [graph, none]
//   metric: eval/success_rate          # optional: what OUT/curves.svg shows
//
// Re-running the same sweep skips finished runs (final_eval.json present), resumes interrupted
// ones from their checkpoint, and restarts those killed before their first checkpoint. Every
// run's config is validated before anything starts, so a typo fails at once.
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>

#include "agent/settings.h"
#include "commands.h"
#include "core/error.h"
#include "core/fs.h"
#include "viz/plot.h"

namespace dgrl::cli {
namespace {

struct SweepRun {
  std::string name, dir;
  std::string group;  // grid combination without the seed
  std::vector<std::string> overrides;
};

std::vector<std::string> string_list(const YAML::Node& n, const std::string& where) {
  std::vector<std::string> out;
  if (!n) return out;
  if (!n.IsSequence()) throw Error(where + ": expected a list, e.g. [a, b]");
  for (const auto& v : n) {
    if (!v.IsScalar()) throw Error(where + ": every entry must be a plain value");
    out.push_back(v.as<std::string>());
  }
  return out;
}

std::string safe_name(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '.' && c != '-' && c != '_') c = '-';
  return s;
}

// Starts `exe args...` with stdout and stderr appended to log; returns the child's pid.
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  pid_t pid = ::fork();
  if (pid < 0) throw Error("dgrl sweep: fork failed");
  if (pid == 0) {
    FILE* f = std::fopen(log.c_str(), "a");
    if (f) {
      ::dup2(fileno(f), STDOUT_FILENO);
      ::dup2(fileno(f), STDERR_FILENO);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    std::_Exit(127);
  }
  return pid;
}

}  // namespace

int sweep(const std::string& file, int jobs, const std::string& exe) {
  if (jobs < 1) throw Error("command line: --jobs must be >= 1");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw Error(file + ": cannot read sweep file (does it exist?)");
  } catch (const YAML::Exception& e) {
    throw Error(file + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) throw Error(file + ": expected a map with config, out, seeds, grid");
  for (const auto& kv : root) {
    std::string k = kv.first.IsScalar() ? kv.first.as<std::string>() : "?";
    if (k != "config" && k != "out" && k != "seeds" && k != "overrides" && k != "grid" &&
        k != "metric")
      throw Error(file + ": unknown key '" + k +
                  "' (valid: config, out, seeds, overrides, grid, metric)");
  }
  if (!root["config"] || !root["out"] || !root["seeds"])
    throw Error(file + ": config, out and seeds are required");
  const std::string config = root["config"].as<std::string>();
  const std::string out = root["out"].as<std::string>();
  const std::string metric =
      root["metric"] ? root["metric"].as<std::string>() : "eval/success_rate";
  const std::vector<std::string> seeds = string_list(root["seeds"], file + ": seeds");
  const std::vector<std::string> common = string_list(root["overrides"], file + ": overrides");
  if (seeds.empty()) throw Error(file + ": seeds: give at least one seed");

  // the grid's product, in file order
  std::vector<std::vector<std::string>> combos = {{}};
  if (root["grid"]) {
    if (!root["grid"].IsMap()) throw Error(file + ": grid: expected a map of key: [values]");
    for (const auto& kv : root["grid"]) {
      const std::string key = kv.first.as<std::string>();
      std::vector<std::string> vals = string_list(kv.second, file + ": grid." + key);
      if (vals.empty()) throw Error(file + ": grid." + key + ": give at least one value");
      std::vector<std::vector<std::string>> next;
      for (const auto& c : combos)
        for (const auto& v : vals) {
          auto d = c;
          d.push_back(key + "=" + v);
          next.push_back(d);
        }
      combos = next;
    }
  }
  std::vector<SweepRun> runs;
  for (const auto& combo : combos)
    for (const auto& seed : seeds) {
      SweepRun r;
      for (const auto& kv : combo) r.group += (r.group.empty() ? "" : "_") + safe_name(kv);
      r.name = (r.group.empty() ? "" : r.group + "_") + "seed-" + safe_name(seed);
      r.dir = out + "/" + r.name;
      r.overrides = common;
      r.overrides.insert(r.overrides.end(), combo.begin(), combo.end());
      r.overrides.push_back("seed=" + seed);
      load_config(config, r.overrides, file + ": run " + r.name);  // validate all before any starts
      runs.push_back(std::move(r));
    }
  make_dirs(out);

  // launch, at most `jobs` at a time
  std::map<pid_t, size_t> running;
  std::vector<int> status(runs.size(), 0);
  size_t next = 0, skipped = 0;
  auto launch = [&](size_t i) {
    const SweepRun& r = runs[i];
    std::vector<std::string> args;
    if (file_exists(r.dir + "/checkpoints/latest")) {
      args = {"train", "--resume", r.dir};
      std::printf("[sweep] resume %s\n", r.name.c_str());
    } else {
      // killed before its first checkpoint: nothing to keep
      if (std::filesystem::exists(r.dir)) std::filesystem::remove_all(r.dir);
      args = {"train", config};
      args.insert(args.end(), r.overrides.begin(), r.overrides.end());
      args.push_back("--out");
      args.push_back(r.dir);
      std::printf("[sweep] start  %s\n", r.name.c_str());
    }
    std::fflush(stdout);
    running[spawn(exe, args, out + "/" + r.name + ".log")] = i;
  };
  while (next < runs.size() || !running.empty()) {
    while (next < runs.size() && static_cast<int>(running.size()) < jobs) {
      if (file_exists(runs[next].dir + "/final_eval.json")) {
        std::printf("[sweep] done   %s (skipped)\n", runs[next].name.c_str());
        ++skipped;
        ++next;
        continue;
      }
      launch(next++);
    }
    if (running.empty()) break;
    int ws = 0;
    pid_t pid = ::wait(&ws);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t i = it->second;
    running.erase(it);
    status[i] = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
    std::printf("[sweep] %s %s%s\n", status[i] == 0 ? "ok    " : "FAILED", runs[i].name.c_str(),
                status[i] == 0 ? ""
                               : (" (exit " + std::to_string(status[i]) + ", see " + out + "/" +
                                  runs[i].name + ".log)")
                                     .c_str());
    std::fflush(stdout);
  }

  // aggregate: final success per group, mean and 95% CI over seeds
  std::map<std::string, std::vector<std::pair<std::string, double>>> finals;
  std::vector<std::string> order;
  std::vector<std::string> done_dirs;
  int failed = 0;
  for (size_t i = 0; i < runs.size(); ++i) {
    const SweepRun& r = runs[i];
    const std::string g = r.group.empty() ? "(base)" : r.group;
    if (!finals.count(g)) order.push_back(g);
    finals[g];
    if (!file_exists(r.dir + "/final_eval.json")) {
      ++failed;
      continue;
    }
    auto j = nlohmann::json::parse(read_file(r.dir + "/final_eval.json"));
    finals[g].emplace_back(r.name, j.at("success_rate").get<double>());
    done_dirs.push_back(r.dir);
  }
  std::string md = "# Sweep " + file + "\n\nbase config `" + config + "`, seeds " +
                   std::to_string(seeds.size()) + ", command `dgrl sweep " + file + " --jobs " +
                   std::to_string(jobs) +
                   "`\n\n| group | runs | final success (mean) | 95% CI | "
                   "per seed |\n|---|---|---|---|---|\n";
  std::string csv = "group,run,final_success_rate\n";
  for (const auto& g : order) {
    const auto& v = finals[g];
    std::vector<double> rates;
    for (const auto& p : v) rates.push_back(p.second);
    const MeanCI m95 = mean_ci95(rates);
    std::string ci = "-";
    if (v.size() >= 2) {
      char buf[64];
      std::snprintf(buf, sizeof(buf), "[%.2f, %.2f]", m95.lo, m95.hi);
      ci = buf;
    }
    std::string per;
    for (const auto& p : v) {
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.2f", p.second);
      per += (per.empty() ? "" : ", ") + std::string(buf);
      csv += g + "," + p.first + "," + buf + "\n";
    }
    char m[32];
    std::snprintf(m, sizeof(m), "%.2f", m95.mean);
    md += "| " + g + " | " + std::to_string(v.size()) + " | " + (v.empty() ? "-" : m) + " | " + ci +
          " | " + per + " |\n";
  }
  write_file_atomic(out + "/summary.md", md);
  write_file_atomic(out + "/summary.csv", csv);
  if (!done_dirs.empty())
    write_file_atomic(out + "/curves.svg",
                      plot_groups_svg(group_runs(done_dirs), metric, metric + " (" + file + ")"));
  std::printf("%s", md.c_str());
  std::printf(
      "[sweep] %zu runs (%zu skipped as finished), %d without a final evaluation; wrote "
      "%s/summary.md, summary.csv%s\n",
      runs.size(), skipped, failed, out.c_str(), done_dirs.empty() ? "" : ", curves.svg");
  return failed == 0 ? 0 : 1;
}

}  // namespace dgrl::cli
