// dgrl: the command-line front end. Every dgrl::Error (bad config, bad file, bad argument, a
// run directory that cannot be written, or one another `dgrl train` holds) becomes one line on
// stderr and exit code 2; a run stopped by a guard (RunStopped: NaN/Inf) gives exit code 3; a
// `dgrl train` stopped by SIGTERM or SIGUSR1 (preemption, a time limit) checkpoints after the
// current episode and exits with kExitStopped (75, sysexits' EX_TEMPFAIL: try again), ready for
// `dgrl train --resume`.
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

using namespace dgrl;

namespace {

constexpr int kExitStopped = 75;

// the signal that asked a training run to stop (0: none yet)
volatile std::sig_atomic_t g_stop_signal = 0;
void request_stop(int sig) { g_stop_signal = sig; }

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
               trainer->config().env.c_str(), trainer->config().high_level.c_str(),
               trainer->config().low.bottleneck ? "DGRL+" : "", trainer->config().low.algo.c_str(),
               trainer->config().planner.geometry.c_str(), trainer->env().spec().protocol.c_str());
  std::fprintf(stderr, "dgrl %s | %s\n", build_version().c_str(),
               blas_kernels().describe().c_str());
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
  std::string hl = high_level.empty() ? t->config().high_level : high_level;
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
  }
  // the numbers above then say more about the search budget than about the planner
  if (r.searches_limited > 0)
    std::fprintf(stderr,
                 "note: %lld of %lld graph searches stopped at their budget (planner.time_limit_ms "
                 "%g, planner.max_expansions %lld) on a graph of %d nodes, and the agent chased "
                 "the goal meanwhile; raise them (0: no limit)\n",
                 r.searches_limited, r.searches, t->config().planner.time_limit_ms,
                 t->config().planner.max_expansions, t->graph().num_nodes());
  return 0;
}

int cmd_export(const std::string& dir, const std::string& out, const std::string& checkpoint) {
  auto t = Trainer::open(dir, cli::checkpoint_name(checkpoint));
  t->export_model(out);
  std::printf("model %s (step %lld, from %s; evaluate with `dgrl eval %s`)\n", out.c_str(),
              t->steps(), dir.c_str(), out.c_str());
  return 0;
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
  for (double y = b.y_min + spacing / 2; y < b.y_max; y += spacing)
    for (double x = b.x_min + spacing / 2; x < b.x_max; x += spacing) {
      if (maze && !maze->point_free(x, y)) continue;
      const double g[2] = {x, y};
      const CodeTuple code = t.agent().encode(g);
      const Vec p = t.agent().decode(code);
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

int cmd_graph_stats(const std::string& dir, bool json, const std::vector<double>& goal,
                    double grid) {
  auto t = Trainer::open(dir);
  const GoalGraph& g = t->graph();
  VQStats vs = t->agent().vq_stats();
  int usable = 0;
  for (int e = 0; e < g.num_edges(); ++e) usable += g.usable(e);
  nlohmann::json j = {{"nodes", g.num_nodes()},
                      {"edges", g.num_edges()},
                      {"usable_edges", usable},
                      {"components", g.connected_components()},
                      {"step", t->steps()},
                      {"codebook",
                       {{"groups", t->agent().settings().vq.groups},
                        {"codes_per_group", t->agent().settings().vq.codes},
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
    const CodeTuple code = t->agent().encode(goal.data());
    const Vec proto = t->agent().decode(code);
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
                  t->agent().settings().vq.codes, vs.perplexity[k]);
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

int cmd_bench_update(const std::vector<int>& hidden, int batch, int obs_dim, int goal_dim,
                     int act_dim, int iters, bool bottleneck, bool json) {
  if (iters <= 0 || batch <= 0 || obs_dim <= 0 || goal_dim <= 0 || act_dim <= 0)
    throw Error("command line: --iters, --batch and the dims must be > 0");
  const double secs =
      cli::td3_update_seconds({hidden, batch, obs_dim, goal_dim, act_dim, bottleneck}, iters);
  const BlasKernels blas = blas_kernels();
  double ups = iters / secs;
  std::string h;
  for (size_t i = 0; i < hidden.size(); ++i) h += (i ? "," : "") + std::to_string(hidden[i]);
  if (json) {
    nlohmann::json j = {{"updates_per_s", ups},
                        {"iters", iters},
                        {"seconds", secs},
                        {"hidden", hidden},
                        {"batch", batch},
                        {"obs_dim", obs_dim},
                        {"goal_dim", goal_dim},
                        {"act_dim", act_dim},
                        {"bottleneck", bottleneck},
                        {"torch_threads", at::get_num_threads()},
                        {"openblas", blas_is_openblas()},
                        {"blas", blas.describe()},
                        {"blas_core", blas.core},
                        {"cpu", cpu_description()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf(
        "updates_per_s %.1f  (%d iters, hidden %s, batch %d, obs %d, goal %d, act %d; %s)\n", ups,
        iters, h.c_str(), batch, obs_dim, goal_dim, act_dim, blas.describe().c_str());
  }
  return 0;
}

int cmd_envs(bool json) {
  // one entry per task and named protocol (the default first), so every variant is listed
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& name : env_names()) {
    std::vector<std::string> protocols = env_protocols(name);
    if (protocols.empty()) protocols.push_back("");
    for (size_t k = 0; k < protocols.size(); ++k) {
      EnvOptions o;
      o.protocol = protocols[k];
      auto env = make_env(name, o);
      const EnvSpec& s = env->spec();
      arr.push_back({{"name", name},
                     {"protocol_name", protocols[k].empty() ? "default" : protocols[k]},
                     {"default", k == 0},
                     {"obs_dim", s.obs_dim},
                     {"goal_dim", s.goal_dim},
                     {"act_dim", s.act_dim},
                     {"max_episode_steps", s.max_episode_steps},
                     {"success_threshold", s.success_threshold},
                     {"reward", s.sparse_reward ? "sparse" : "dense"},
                     {"protocol", s.protocol}});
    }
  }
  if (json) {
    std::cout << arr.dump(2) << "\n";
  } else {
    for (const auto& e : arr)
      std::printf("%-16s %-14s %s\n", e["name"].get<std::string>().c_str(),
                  e["protocol_name"].get<std::string>().c_str(),
                  e["protocol"].get<std::string>().c_str());
  }
  return 0;
}

int cmd_envs_show(const std::string& name, const std::string& protocol, bool xml) {
  EnvOptions o;
  o.protocol = protocol;
  auto env = make_env(name, o);
  if (xml) {
    std::string x = env->mjcf();
    if (x.empty()) throw Error("env " + name + ": has no MJCF (not a MuJoCo env)");
    std::cout << x;
    if (x.back() != '\n') std::cout << "\n";
    return 0;
  }
  const EnvSpec& s = env->spec();
  nlohmann::json j = {{"name", name},
                      {"obs_dim", s.obs_dim},
                      {"goal_dim", s.goal_dim},
                      {"act_dim", s.act_dim},
                      {"max_episode_steps", s.max_episode_steps},
                      {"success_threshold", s.success_threshold},
                      {"reward", s.sparse_reward ? "sparse" : "dense"},
                      {"goal_low", s.goal_low},
                      {"goal_high", s.goal_high},
                      {"protocols", env_protocols(name)},
                      {"protocol", s.protocol}};
  std::cout << j.dump(2) << "\n";
  return 0;
}

// This executable's path, for child processes (sweep).
std::string self_exe(const char* argv0) {
  char buf[4096];
  ssize_t n = ::readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return argv0;
  buf[n] = 0;
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  ensure_fast_blas_kernels(argv);  // may exec this program again; so it comes first
  keep_freed_memory_in_heap();     // before libtorch allocates its first tensor
  pin_compute_threads();
  CLI::App app{"dgrl: goal-conditioned RL with discrete goal codes as the planner's state"};
  app.require_subcommand(1);
  app.set_version_flag("--version", build_version());

  auto* train = app.add_subcommand("train", "train an agent (or continue one with --resume)");
  std::string config, out, resume;
  std::vector<std::string> overrides;
  bool help_config = false;
  train->add_option("config", config, "CONFIG.yaml");
  train->add_option("overrides", overrides, "key=value overrides (dotted keys)");
  train->add_option("--out", out, "run directory to create");
  train->add_option("--resume", resume, "run directory to continue from its last checkpoint");
  train->add_flag("--help-config", help_config, "list every config key with its default and doc");
  double wait_lock = 0;
  train->add_option("--wait-lock", wait_lock,
                    "seconds to wait for another dgrl train to release the run directory "
                    "(a requeued task whose predecessor is still stopping); default 0")
      ->check(CLI::NonNegativeNumber);

  auto* eval = app.add_subcommand("eval", "evaluate a run with the documented protocol");
  std::string eval_dir, eval_hl;
  int episodes = 50;
  bool eval_json = false;
  std::vector<std::string> eval_overrides;
  eval->add_option("run_dir", eval_dir, "run directory")->required();
  eval->add_option("planner_overrides", eval_overrides,
                   "planner.KEY=VALUE settings to evaluate under instead of the run's (e.g. "
                   "planner.horizon=10 planner.geometry=octomap); results go to "
                   "eval_<hl>~<changes>.json");
  eval->add_option("--episodes", episodes, "evaluation episodes")->check(CLI::Range(1, 1000000));
  eval->add_option("--high-level", eval_hl, "graph | learned | none (default: the run's)")
      ->check(CLI::IsMember({"graph", "learned", "none"}));
  std::string eval_protocol;
  eval->add_option("--protocol", eval_protocol,
                   "evaluate under another named protocol of the task (see `dgrl envs`)");
  eval->add_flag("--json", eval_json, "print JSON");
  EvalOptions eval_opts;
  eval->add_option("--seed", eval_opts.seed,
                   "evaluation stream seed (default: the run's train.eval_seed, 1000000 + seed); "
                   "another seed checks a number on episodes nobody chose: eval_<hl>+seed<S>.json")
      ->check(CLI::NonNegativeNumber);
  eval->add_flag("--adapt", eval_opts.adapt,
                 "test-time adaptation: keep pruned edges across episodes (eval_<hl>+adapt.json; "
                 "labelled, never a headline number)");
  std::string eval_actions;
  eval->add_option("--actions", eval_actions,
                   "deterministic | stochastic (default: the run's train.eval_stochastic)")
      ->check(CLI::IsMember({"deterministic", "stochastic"}));

  auto* exportc = app.add_subcommand(
      "export", "the trained model alone (policies, graph; no replay), to evaluate and share");
  std::string export_dir, export_out, export_ckpt;
  exportc->add_option("run_dir", export_dir, "run directory")->required();
  exportc->add_option("--out", export_out, "model directory to create")->required();
  exportc->add_option("--checkpoint", export_ckpt,
                      "checkpoint file name or step (default: latest)");

  auto* graph = app.add_subcommand("graph", "inspect a run's goal graph");
  graph->require_subcommand(1);
  auto* gstats = graph->add_subcommand("stats", "nodes, edges, components, codebook usage");
  std::string graph_dir;
  bool graph_json = false;
  gstats->add_option("run_dir", graph_dir, "run directory")->required();
  gstats->add_flag("--json", graph_json, "print JSON");
  std::vector<double> stats_goal;
  gstats
      ->add_option("--goal", stats_goal,
                   "also print the code this goal quantizes to and its decoded prototype (X,Y)")
      ->delimiter(',');
  double stats_grid = 0;
  gstats->add_option("--goal-grid", stats_grid,
                     "also sum up decode(encode(g)) - g over a grid of this spacing on the "
                     "maze's free space (or the goal box): how precisely the codes cover it");

  auto* bench = app.add_subcommand("bench", "throughput benchmarks");
  bench->require_subcommand(1);
  auto* bupdate = bench->add_subcommand("update", "one low-level TD3 update");
  std::vector<int> hidden{300, 300};
  int batch = 128, obs_dim = 30, goal_dim = 2, act_dim = 8, iters = 500;
  bool bench_json = false, bench_bottleneck = false;
  bupdate->add_option("--hidden", hidden, "hidden sizes")->delimiter(',');
  bupdate->add_option("--batch", batch, "batch size");
  bupdate->add_option("--obs-dim", obs_dim, "observation size");
  bupdate->add_option("--goal-dim", goal_dim, "goal size");
  bupdate->add_option("--act-dim", act_dim, "action size");
  bupdate->add_option("--iters", iters, "timed updates");
  bupdate->add_flag("--bottleneck", bench_bottleneck, "include the VQ bottleneck and its losses");
  bupdate->add_flag("--json", bench_json, "print JSON");

  auto* benv = bench->add_subcommand("env", "environment steps/s under random actions");
  std::string bench_env_name = "pointmaze-u";
  long long bench_env_steps = 200000;
  bool bench_env_json = false;
  benv->add_option("--env", bench_env_name, "task name");
  benv->add_option("--steps", bench_env_steps, "steps to time");
  benv->add_flag("--json", bench_env_json, "print JSON");
  std::vector<int> bench_vec;
  benv->add_option("--vec", bench_vec, "VecEnv sizes to time with 1 and 2 threads, e.g. 1,2,4,8")
      ->delimiter(',');

  auto* gexport =
      graph->add_subcommand("export", "the goal graph as json, dot, graphml, svg or png");
  cli::GraphExportOptions gx;
  gexport->add_option("run_dir", gx.run_dir, "run directory")->required();
  gexport->add_option("--format", gx.format, "json | dot | graphml | svg | png")->required();
  gexport->add_option("--out", gx.out, "output file")->required();
  gexport->add_option("--checkpoint", gx.checkpoint, "checkpoint step or file (default: latest)");
  gexport->add_option("--plan", gx.plan_episode,
                      "draw this evaluation episode's plan and trajectory (svg/png)");
  gexport->add_option("--color-group", gx.color_group, "code group that colours the nodes");
  gexport->add_option("--max-edges", gx.max_edges,
                      "svg/png: draw at most this many edges, the most observed (0: all; default " +
                          std::to_string(gx.max_edges) + ")");

  auto* plotc = app.add_subcommand("plot", "learning curves of runs, mean and 95% CI over seeds");
  cli::PlotCommand pc;
  plotc->add_option("run_dirs", pc.run_dirs, "run directories (grouped by config, seeds pooled)")
      ->required();
  plotc->add_option("--metric", pc.metric, "metrics.csv column (default eval/success_rate)");
  plotc->add_option("--out", pc.out, "FILE.svg or FILE.png")->required();
  plotc->add_option("--title", pc.title, "plot title (default: the metric)");

  auto* reportc = app.add_subcommand("report", "one self-contained HTML page for run directories");
  cli::ReportCommand rc;
  reportc->add_option("run_dirs", rc.run_dirs, "run directories")->required();
  reportc->add_option("--out", rc.out, "FILE.html")->required();
  reportc->add_option("--title", rc.title, "page title");
  reportc->add_option("--plan", rc.plan_episode,
                      "evaluation episode whose plan is drawn (-1: none)");

  auto* comparec =
      app.add_subcommand("compare", "success, speed and planning cost per task and high level");
  std::vector<std::string> compare_dirs;
  bool compare_json = false;
  comparec->add_option("run_dirs", compare_dirs, "run directories")->required();
  comparec->add_flag("--json", compare_json, "print JSON");

  auto* sweepc = app.add_subcommand(
      "sweep", "seeds x overrides, here N at a time or as a Slurm job array, aggregated");
  std::string sweep_file;
  cli::SweepOptions sweep_opts;
  sweepc->add_option("sweep_file", sweep_file, "SWEEP.yaml")->required();
  sweepc->add_option("--jobs", sweep_opts.jobs, "local: runs at a time (each pinned to one thread)");
  sweepc->add_option("--backend", sweep_opts.backend, "local (default) | slurm")
      ->check(CLI::IsMember({"local", "slurm"}));
  sweepc->add_option("--partition", sweep_opts.partition, "slurm: sbatch --partition");
  sweepc->add_option("--time", sweep_opts.time, "slurm: sbatch --time, e.g. 04:00:00");
  sweepc->add_option("--cpus-per-task", sweep_opts.cpus_per_task,
                     "slurm: sbatch --cpus-per-task (and the run's BLAS threads)")
      ->check(CLI::PositiveNumber);
  sweepc->add_option("--mem", sweep_opts.mem, "slurm: sbatch --mem, e.g. 8G");
  sweepc->add_option("--sbatch-arg", sweep_opts.sbatch_args,
                     "slurm: a further sbatch argument, e.g. --sbatch-arg=--qos=long (repeatable)");
  sweepc->add_option("--signal-grace", sweep_opts.signal_grace,
                     "slurm: seconds before the time limit at which a task checkpoints and requeues")
      ->check(CLI::PositiveNumber);
  sweepc->add_flag("--wait", sweep_opts.wait, "slurm: wait for the job array, then summarize");
  sweepc->add_flag("--status", sweep_opts.status,
                   "each run's state: finished, running, pending, interrupted, failed, new");
  sweepc->add_option("--run-task", sweep_opts.run_task, "internal: run task I inside a Slurm job")
      ->group("");

  auto* bplan = bench->add_subcommand("plan", "graph search time by graph size, geometry checks/s");
  std::string bplan_env = "antmaze";
  std::vector<int> bplan_sizes = {100, 1000, 10000};
  int bplan_queries = 200;
  bool bplan_json = false;
  bplan->add_option("--env", bplan_env, "task whose maze the graphs and checks use");
  bplan->add_option("--nodes", bplan_sizes, "graph sizes, e.g. 100,1000,10000")->delimiter(',');
  std::vector<std::string> bplan_graphs;
  bplan->add_option("--graph", bplan_graphs,
                    "goal graph JSON files (a run's graph.json) to search as well");
  bplan->add_option("--queries", bplan_queries, "searches per size");
  bplan->add_flag("--json", bplan_json, "print JSON");

  auto* bagents =
      bench->add_subcommand("agents", "hours per 1M env steps for agent configs, with shares");
  std::vector<std::string> bagents_configs;
  long long bagents_warmup = 2000, bagents_steps = 2000;
  bool bagents_json = false;
  bagents->add_option("configs", bagents_configs, "config files")->required();
  bagents->add_option("--warmup", bagents_warmup, "random-action steps before timing");
  bagents->add_option("--steps", bagents_steps, "learning steps timed");
  bagents->add_flag("--json", bagents_json, "print JSON");

  auto* bblas = bench->add_subcommand(
      "blas", "times OpenBLAS's kernel sets on this CPU and names the fastest");
  cli::BenchBlasOptions bblas_opts;
  bblas->add_option("--seconds", bblas_opts.seconds, "timing per product and kernel set");
  bblas->add_option("--update-iters", bblas_opts.update_iters, "timed TD3 updates per set");
  bblas->add_option("--rounds", bblas_opts.rounds, "passes over the sets; each set's best counts");
  bblas->add_flag("--json", bblas_opts.json, "print JSON");
  bblas->add_flag("--best", bblas_opts.best,
                  "print only the fastest set's name, e.g. OPENBLAS_CORETYPE=$(dgrl bench blas "
                  "--best)");
  bblas->add_flag("--child", bblas_opts.child, "internal: time this process's kernels")->group("");

  cli::RenderCommand render_cmd;
  auto* renderc = cli::add_render_command(app, render_cmd);
  cli::BenchRenderCommand bench_render_cmd;
  auto* brender = cli::add_bench_render_command(*bench, bench_render_cmd);

  cli::DemoFactorizationCommand demo_fact;
  auto* demo_factc = cli::add_demo_command(app, demo_fact);

  auto* envs = app.add_subcommand("envs", "list the registered tasks and their protocols");
  bool envs_json = false;
  envs->add_flag("--json", envs_json, "print JSON");
  auto* envs_show = envs->add_subcommand("show", "one task: its spec, or its generated MJCF");
  std::string show_name, show_protocol;
  bool show_xml = false;
  envs_show->add_option("name", show_name, "task name")->required();
  envs_show->add_option("--protocol", show_protocol, "named protocol (default: the task's)");
  envs_show->add_flag("--xml", show_xml, "print the generated MJCF");

  // A file-size limit (ulimit -f) then fails a write with EFBIG, which is reported like a full
  // disk, instead of killing the process in the middle of a file.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::fprintf(stderr, "error: command line: %s (see dgrl --help)\n", e.what());
    return 2;
  }
  try {
    if (*train) return cmd_train(config, overrides, out, resume, help_config, wait_lock);
    if (*eval) {
      eval_opts.protocol = eval_protocol;
      if (!eval_actions.empty()) eval_opts.stochastic = eval_actions == "stochastic" ? 1 : 0;
      return cmd_eval(eval_dir, eval_overrides, episodes, eval_hl, eval_opts, eval_json);
    }
    if (*gstats) return cmd_graph_stats(graph_dir, graph_json, stats_goal, stats_grid);
    if (*exportc) return cmd_export(export_dir, export_out, export_ckpt);
    if (*gexport) return cli::graph_export(gx);
    if (*plotc) return cli::plot(pc);
    if (*renderc) return cli::render(render_cmd);
    if (*demo_factc) return cli::demo_factorization(demo_fact);
    if (*brender) return cli::bench_render(bench_render_cmd);
    if (*bblas) return cli::bench_blas(bblas_opts, self_exe(argv[0]));
    if (*bagents)
      return cli::bench_agents(bagents_configs, bagents_warmup, bagents_steps, bagents_json);
    if (*bplan)
      return cli::bench_plan(bplan_env, bplan_sizes, bplan_graphs, bplan_queries, bplan_json);
    if (*reportc) return cli::report(rc);
    if (*comparec) return cli::compare(compare_dirs, compare_json);
    if (*sweepc) return cli::sweep(sweep_file, sweep_opts, self_exe(argv[0]));
    if (*bupdate)
      return cmd_bench_update(hidden, batch, obs_dim, goal_dim, act_dim, iters, bench_bottleneck,
                              bench_json);
    if (*benv) return cli::bench_env(bench_env_name, bench_env_steps, bench_vec, bench_env_json);
    if (*envs_show) return cmd_envs_show(show_name, show_protocol, show_xml);
    if (*envs) return cmd_envs(envs_json);
  } catch (const RunStopped& e) {
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return 3;
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
