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
//
// Backends: "local" (default) runs child processes here, --jobs at a time. "slurm" submits the
// unfinished runs as one Slurm job array (task i = run i of the sweep's order) with
// `--requeue --signal=B:USR1@<grace>`; each task runs `dgrl sweep SWEEP.yaml --run-task i`, the
// same start/resume/skip decision as the local backend's, with dgrl train as a child that gets
// the job's signals forwarded (it checkpoints and stops) and a requeue of the task when it
// stopped unfinished. The batch script is written to OUT/slurm/sweep.sbatch, the job id to
// OUT/slurm/job_id. `--status` reads each run's state from its directory and squeue.
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "agent/settings.h"
#include "commands.h"
#include "core/error.h"
#include "core/fs.h"
#include "sweep_slurm.h"
#include "viz/plot.h"
#include "viz/stats.h"

namespace dgrl::cli {
namespace {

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

}  // namespace

namespace {

// The sweep file's runs, validated.
struct SweepPlan {
  std::string file, config, out, metric;
  std::vector<std::string> seeds;
  std::vector<SweepRun> runs;
};

SweepPlan load_plan(const std::string& file) {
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
  SweepPlan p;
  p.file = file;
  p.config = root["config"].as<std::string>();
  p.out = root["out"].as<std::string>();
  p.metric = root["metric"] ? root["metric"].as<std::string>() : "eval/success_rate";
  p.seeds = string_list(root["seeds"], file + ": seeds");
  const std::vector<std::string> common = string_list(root["overrides"], file + ": overrides");
  if (p.seeds.empty()) throw Error(file + ": seeds: give at least one seed");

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
  for (const auto& combo : combos)
    for (const auto& seed : p.seeds) {
      SweepRun r;
      for (const auto& kv : combo) r.group += (r.group.empty() ? "" : "_") + safe_name(kv);
      r.name = (r.group.empty() ? "" : r.group + "_") + "seed-" + safe_name(seed);
      r.dir = p.out + "/" + r.name;
      r.overrides = common;
      r.overrides.insert(r.overrides.end(), combo.begin(), combo.end());
      r.overrides.push_back("seed=" + seed);
      load_config(p.config, r.overrides, file + ": run " + r.name);  // validate all first
      p.runs.push_back(std::move(r));
    }
  return p;
}

std::string trim_id(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

bool finished(const SweepRun& r) { return file_exists(r.dir + "/final_eval.json"); }

// The `dgrl train` arguments that start or continue a run; a run killed before its first
// checkpoint has nothing to keep and starts again. Prints what it does.
std::vector<std::string> train_args(const SweepPlan& p, const SweepRun& r) {
  std::vector<std::string> args;
  if (file_exists(r.dir + "/checkpoints/latest")) {
    args = {"train", "--resume", r.dir};
    std::printf("[sweep] resume %s\n", r.name.c_str());
  } else {
    if (std::filesystem::exists(r.dir)) std::filesystem::remove_all(r.dir);
    args = {"train", p.config};
    args.insert(args.end(), r.overrides.begin(), r.overrides.end());
    args.push_back("--out");
    args.push_back(r.dir);
    std::printf("[sweep] start  %s\n", r.name.c_str());
  }
  std::fflush(stdout);
  return args;
}

std::string log_of(const SweepPlan& p, const SweepRun& r) { return p.out + "/" + r.name + ".log"; }

int run_local(const SweepPlan& p, int jobs, const std::string& exe, size_t* skipped) {
  std::map<pid_t, size_t> running;
  size_t next = 0;
  while (next < p.runs.size() || !running.empty()) {
    while (next < p.runs.size() && static_cast<int>(running.size()) < jobs) {
      if (finished(p.runs[next])) {
        std::printf("[sweep] done   %s (skipped)\n", p.runs[next].name.c_str());
        ++*skipped;
        ++next;
        continue;
      }
      running[spawn_logged(exe, train_args(p, p.runs[next]), log_of(p, p.runs[next]))] = next;
      ++next;
    }
    if (running.empty()) break;
    int ws = 0;
    pid_t pid = ::wait(&ws);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const size_t i = it->second;
    running.erase(it);
    const int status = WIFEXITED(ws) ? WEXITSTATUS(ws) : 128 + WTERMSIG(ws);
    std::printf(
        "[sweep] %s %s%s\n", status == 0 ? "ok    " : "FAILED", p.runs[i].name.c_str(),
        status == 0
            ? ""
            : (" (exit " + std::to_string(status) + ", see " + log_of(p, p.runs[i]) + ")").c_str());
    std::fflush(stdout);
  }
  return 0;
}

// Final success per group: mean and IQM with their bootstrap intervals, k of n >= 0.8, into
// OUT/summary.md, summary.csv and curves.svg. Returns the runs without a final evaluation.
int summarize(const SweepPlan& p, const std::string& command, size_t skipped) {
  std::map<std::string, std::vector<std::pair<std::string, double>>> finals;
  std::vector<std::string> order, done_dirs;
  int failed = 0;
  for (const SweepRun& r : p.runs) {
    const std::string g = r.group.empty() ? "(base)" : r.group;
    if (!finals.count(g)) order.push_back(g);
    finals[g];
    if (!finished(r)) {
      ++failed;
      continue;
    }
    auto j = nlohmann::json::parse(read_file(r.dir + "/final_eval.json"));
    finals[g].emplace_back(r.name, j.at("success_rate").get<double>());
    done_dirs.push_back(r.dir);
  }
  auto f2 = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.2f", v);
    return std::string(b);
  };
  std::string md = "# Sweep " + p.file + "\n\nbase config `" + p.config + "`, seeds " +
                   std::to_string(p.seeds.size()) + ", command `" + command +
                   "`; final success over seeds: mean and IQM with 95% percentile-bootstrap "
                   "intervals\n\n| group | runs | mean [95% CI] | IQM [95% CI] | >= 0.8 | per seed "
                   "|\n|---|---|---|---|---|---|\n";
  std::string csv = "group,run,final_success_rate\n";
  for (const auto& g : order) {
    const auto& v = finals[g];
    std::vector<double> rates;
    for (const auto& q : v) rates.push_back(q.second);
    const SeedStats st = seed_stats(rates, 0.8);
    auto with_ci = [&](double x, double lo, double hi) {
      if (v.empty()) return std::string("-");
      return f2(x) + (v.size() >= 2 ? " [" + f2(lo) + ", " + f2(hi) + "]" : "");
    };
    std::string per;
    for (const auto& q : v) {
      per += (per.empty() ? "" : ", ") + f2(q.second);
      csv += g + "," + q.first + "," + f2(q.second) + "\n";
    }
    md += "| " + g + " | " + std::to_string(v.size()) + " | " +
          with_ci(st.mean, st.mean_lo, st.mean_hi) + " | " + with_ci(st.iqm, st.iqm_lo, st.iqm_hi) +
          " | " + std::to_string(st.at_least) + " of " + std::to_string(v.size()) + " | " + per +
          " |\n";
  }
  write_file_atomic(p.out + "/summary.md", md);
  write_file_atomic(p.out + "/summary.csv", csv);
  if (!done_dirs.empty())
    write_file_atomic(p.out + "/curves.svg", plot_groups_svg(group_runs(done_dirs), p.metric,
                                                             p.metric + " (" + p.file + ")"));
  std::printf("%s", md.c_str());
  std::printf(
      "[sweep] %zu runs (%zu skipped as finished), %d without a final evaluation; wrote "
      "%s/summary.md, summary.csv%s\n",
      p.runs.size(), skipped, failed, p.out.c_str(), done_dirs.empty() ? "" : ", curves.svg");
  return failed;
}

}  // namespace

int sweep(const std::string& file, const SweepOptions& o, const std::string& exe) {
  if (o.jobs < 1) throw Error("command line: --jobs must be >= 1");
  if (o.backend != "local" && o.backend != "slurm")
    throw Error("command line: --backend must be local or slurm (got '" + o.backend + "')");
  const SweepPlan p = load_plan(file);
  make_dirs(p.out);
  if (o.run_task >= 0)
    return slurm_run_task(p.runs, o.run_task, exe,
                          [&](size_t i) { return train_args(p, p.runs[i]); });
  if (o.status) return sweep_status(p.out, p.runs);
  size_t skipped = 0;
  std::string command = "dgrl sweep " + file;
  if (o.backend == "slurm") {
    // what is neither finished nor still in the sweep's last job array goes in a new one
    const std::set<size_t> queued = slurm_queued(p.out);
    std::vector<size_t> todo;
    for (size_t i = 0; i < p.runs.size(); ++i) {
      if (finished(p.runs[i]))
        ++skipped;
      else if (!queued.count(i))
        todo.push_back(i);
    }
    if (todo.empty() && !queued.empty())
      std::printf("[sweep] %zu runs still queued in job %s; nothing new to submit\n", queued.size(),
                  trim_id(read_file(p.out + "/slurm/job_id")).c_str());
    if (!todo.empty()) slurm_submit(file, p.out, p.runs, todo, o, exe);
    // still in the queue: the summary comes with --wait or a call once the array is done
    if (o.wait)
      slurm_wait(p.out, p.runs);
    else if (!todo.empty() || !queued.empty())
      return 0;
    command += " --backend slurm";
  } else {
    run_local(p, o.jobs, exe, &skipped);
    command += " --jobs " + std::to_string(o.jobs);
  }
  return summarize(p, command, skipped) == 0 ? 0 : 1;
}

int sweep(const std::string& file, int jobs, const std::string& exe) {
  SweepOptions o;
  o.jobs = jobs;
  return sweep(file, o, exe);
}

}  // namespace dgrl::cli
