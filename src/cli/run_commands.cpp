// dgrl train, eval and export: a run directory's life from the command line. main.cpp parses
// the arguments; these turn them into a Trainer's work and its one-line results.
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

constexpr int kExitStopped = 75;

// the signal that asked a training run to stop (0: none yet)
volatile std::sig_atomic_t g_stop_signal = 0;
void request_stop(int sig) { g_stop_signal = sig; }

}  // namespace

int cmd_train(const std::string& config, const std::vector<std::string>& overrides,
              const std::string& out, const std::string& resume, bool help_config,
              double wait_lock) {
  if (help_config) {
    RunConfig cfg;
    std::cout << make_schema(&cfg).describe();
    return 0;
  }
  std::unique_ptr<Trainer> trainer;
  std::unique_ptr<RunLock> lock;  // one writer per run directory, held until the process ends
  if (!resume.empty()) {
    // with --resume there is no CONFIG.yaml: the first positional is an override
    std::vector<std::string> given = overrides;
    if (!config.empty()) given.insert(given.begin(), config);
    long long total = 0;
    for (const auto& o : given) {
      if (o.rfind("total_steps=", 0) != 0)
        throw Error("command line: only total_steps=N may be given with --resume (got '" + o +
                    "'); the run's config.yaml holds the rest");
      RunConfig tmp;
      make_schema(&tmp).set("total_steps", o.substr(12), "command line");
      total = tmp.train.total_steps;
    }
    // checked before the lock, which would make a run directory of a mistyped name; a .lock
    // alone is a run whose writer has not written its config.yaml yet
    if (!file_exists(resume + "/config.yaml") && !file_exists(resume + "/.lock"))
      throw Error(resume + ": not a run directory (no config.yaml; create one with `dgrl train`)");
    lock = RunLock::acquire(resume, wait_lock);
    trainer = Trainer::resume(resume, total);
    std::fprintf(stderr, "resuming %s at step %lld\n", resume.c_str(), trainer->steps());
  } else {
    if (config.empty()) throw Error("command line: dgrl train needs CONFIG.yaml (or --resume DIR)");
    if (out.empty()) throw Error("command line: dgrl train needs --out RUN_DIR");
    RunConfig cfg = load_config(config, overrides);
    const bool made = !std::filesystem::exists(out);
    lock = RunLock::acquire(out, wait_lock);
    try {
      trainer = std::make_unique<Trainer>(cfg, out);
    } catch (const Error&) {
      // a directory made only to hold the lock does not stay behind a refused config
      std::error_code ec;
      if (made) std::filesystem::remove_all(out, ec);
      throw;
    }
  }
  trainer->add_writer(std::make_unique<cli::TensorBoardWriter>());
  const std::string dir = resume.empty() ? out : resume;
  std::fprintf(stderr, "env %s | high level %s | low level %s%s | geometry %s | protocol: %s\n",
               trainer->config().env.c_str(), high_level_name(trainer->config().high_level),
               trainer->config().low.bottleneck ? "DGRL+" : "",
               enum_name(low_level_algos(), trainer->config().low.algo),
               enum_name(geometry_mode_names(), trainer->config().planner.geometry),
               trainer->env().spec().protocol.c_str());
  std::fprintf(stderr, "dgrl %s | %s | %d compute thread%s\n", build_version().c_str(),
               blas_kernels().describe().c_str(), compute_threads(),
               compute_threads() == 1 ? "" : "s");
  // a stop request (preemption, a time limit) ends the current episode and checkpoints; a
  // second signal ends the process as before (SA_RESETHAND); system calls under way go on
  struct sigaction sa {};
  sa.sa_handler = request_stop;
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGTERM, SIGUSR1}) sigaction(sig, &sa, nullptr);
  trainer->stop_on(&g_stop_signal);
  RunSummary s = trainer->run();
  if (s.stopped) {
    std::printf("stopped by signal %d at step %lld; resume with dgrl train --resume %s\n",
                static_cast<int>(g_stop_signal), s.steps, dir.c_str());
    return kExitStopped;
  }
  std::printf("success_rate %.3f (%d episodes, %s protocol, high level %s)\n",
              s.final_eval.success_rate, s.final_eval.episodes, s.final_eval.env.c_str(),
              s.final_eval.high_level.c_str());
  std::printf("run_dir %s\n", dir.c_str());
  std::printf("steps %lld wall_seconds %.1f\n", s.steps, s.wall_seconds);
  return 0;
}

int cmd_eval(const std::string& dir, const std::vector<std::string>& planner_overrides,
             int episodes, const std::string& high_level, const EvalOptions& opts, bool json) {
  auto t = Trainer::open(dir);
  const std::vector<std::string> unchanged = t->override_planner(planner_overrides);
  std::string hl = high_level.empty() ? high_level_name(t->config().high_level) : high_level;
  std::vector<EpisodeTrace> traces;
  EvalResult r = t->evaluate(hl, episodes, &traces, {}, opts);
  const std::string& protocol = opts.protocol;
  // eval_<hl>.json, eval_<hl>@<protocol>.json under another protocol, and ~<changes> appended
  // under other planner settings ("~horizon=10,geometry=octomap"), then +seed<S> for another
  // evaluation stream, +adapt for test-time adaptation and +stochastic / +deterministic for the
  // other action mode, so none overwrites another
  std::string changes;
  for (const std::string& o : planner_overrides)
    changes += (changes.empty() ? "~" : ",") + o.substr(std::string("planner.").size());
  for (char& ch : changes)
    if (ch == '/' || ch == ' ') ch = '_';
  std::string variant;
  if (opts.seed >= 0 && opts.seed != eval_seed(t->config()))
    variant += "+seed" + std::to_string(opts.seed);
  if (opts.adapt) variant += "+adapt";
  if (opts.stochastic >= 0 && (opts.stochastic == 1) != t->config().train.eval_stochastic)
    variant += opts.stochastic == 1 ? "+stochastic" : "+deterministic";
  const std::string stem =
      dir + "/eval_" + hl + (protocol.empty() ? "" : "@" + protocol) + changes + variant;
  // The name keeps every override given, so that scripts find the file under the name they
  // asked for; the note says when one of them is the same evaluation as without it.
  for (const std::string& o : unchanged)
    std::fprintf(stderr,
                 "note: %s is this run's own setting and changes nothing, though the file name "
                 "(%s.json) lists it\n",
                 o.c_str(), stem.substr(dir.size() + 1).c_str());
  write_file_atomic(stem + "_plans.jsonl", t->plans_jsonl(traces));
  // kept in the run for `dgrl compare` (the same low level under each high level)
  nlohmann::json j = nlohmann::json::parse(r.to_json());
  j["step"] = t->steps();
  write_file_atomic(stem + ".json", j.dump(2) + "\n");
  if (json) {
    std::cout << r.to_json() << "\n";
  } else {
    std::printf(
        "env %s  high level %s  episodes %d\nsuccess_rate %.3f  mean_steps %.1f  "
        "mean_final_distance %.3f  replans/episode %.2f\npath/geodesic %.2f  high-level "
        "ms/step %.3f  subgoal distance %.2f  geometry %s\nprotocol: %s\nevaluation seed %lld, "
        "%s actions, %s\n",
        r.env.c_str(), r.high_level.c_str(), r.episodes, r.success_rate, r.mean_steps,
        r.mean_final_distance, r.replans_per_episode, r.path_ratio, r.decision_ms_per_step,
        r.subgoal_distance, r.geometry.c_str(), r.protocol.c_str(), r.eval_seed,
        r.stochastic ? "sampled" : "deterministic",
        r.adaptation ? "ADAPTATION: planner state carried across episodes (not a headline number)"
                     : "independent episodes");
    // an ant on its back is a lost episode whatever the plan: tells such failures from wrong routes
    if (t->env().spec().can_flip)
      std::printf("ended upside down %.3f (%d of %d episodes)\n", r.flipped_rate,
                  static_cast<int>(std::lround(r.flipped_rate * r.episodes)), r.episodes);
    if (r.high_level == "graph" && r.geometry != "none")
      std::printf("geometry %s: %lld path edges checked, %lld needed OMPL, %lld blocked\n",
                  r.geometry.c_str(), r.edge_checks, r.motion_plans, r.edges_blocked);
  }
  // the numbers above then say more about the search budget than about the planner
  if (r.searches_limited > 0)
    std::fprintf(stderr,
                 "note: %lld of %lld graph searches stopped at their budget "
                 "(planner.max_expansions %lld) on a graph of %d nodes, and the agent chased the "
                 "goal meanwhile; raise it (0: no limit)\n",
                 r.searches_limited, r.searches, t->config().planner.max_expansions,
                 t->graph().num_nodes());
  return 0;
}

int cmd_export(const std::string& dir, const std::string& out, const std::string& checkpoint) {
  auto t = Trainer::open(dir, cli::checkpoint_name(checkpoint));
  t->export_model(out);
  std::printf("model %s (step %lld, from %s; evaluate with `dgrl eval %s`)\n", out.c_str(),
              t->steps(), dir.c_str(), out.c_str());
  return 0;
}

}  // namespace dgrl::cli
