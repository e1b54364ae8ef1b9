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
#include "learning/adam_kernel.h"
#include "learning/low_level.h"
#include "learning/td3_agent.h"
#include "learning/threads.h"
#include "render_command.h"
#include "tuning/blas.h"
#include "tuning/heap.h"
#include "tuning/machine.h"

using namespace dgrl;

namespace {

int cmd_bench_update(const std::vector<int>& hidden, int batch, int obs_dim, int goal_dim,
                     int act_dim, int iters, int threads, bool bottleneck, bool json) {
  if (iters <= 0 || batch <= 0 || obs_dim <= 0 || goal_dim <= 0 || act_dim <= 0 || threads <= 0)
    throw Error("command line: --iters, --batch, --threads and the dims must be > 0");
  set_compute_threads(threads);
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
                        {"adam_kernel", adam_kernel::best_name()},
                        {"cpu", cpu_description()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf(
        "updates_per_s %.1f  (%d iters, hidden %s, batch %d, obs %d, goal %d, act %d; %s; Adam "
        "%s)\n",
        ups, iters, h.c_str(), batch, obs_dim, goal_dim, act_dim, blas.describe().c_str(),
        adam_kernel::best_name());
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
    // columns as wide as their longest entry, so a long task name does not shift its row
    int name_w = 0, protocol_w = 0;
    for (const auto& e : arr) {
      name_w = std::max(name_w, static_cast<int>(e["name"].get<std::string>().size()));
      protocol_w =
          std::max(protocol_w, static_cast<int>(e["protocol_name"].get<std::string>().size()));
    }
    for (const auto& e : arr)
      std::printf("%-*s  %-*s  %s\n", name_w, e["name"].get<std::string>().c_str(), protocol_w,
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
                      {"goal_part_dim", s.goal_part_dim},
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
  train
      ->add_option("--wait-lock", wait_lock,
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
  std::vector<std::string> high_levels;  // the config's words for high_level
  for (const auto& k : high_level_kinds()) high_levels.push_back(k.name);
  eval->add_option("--high-level", eval_hl,
                   enum_choices(high_level_kinds()) + " (default: the run's)")
      ->check(CLI::IsMember(high_levels));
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
  auto* gcodes = graph->add_subcommand(
      "codes", "the code of every cell of a grid task's goals, group by group (visual mazes)");
  std::string codes_dir;
  bool codes_json = false;
  gcodes->add_option("run_dir", codes_dir, "run directory")->required();
  gcodes->add_flag("--json", codes_json, "print JSON");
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
                     "maze's free space (or the goal box): how precisely the codes cover it, "
                     "which of x and y each code group follows, and what codes the task's "
                     "held-out goals get");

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
  int bench_threads = 1;
  bupdate->add_option("--threads", bench_threads, "compute threads (train.threads)");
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
  sweepc->add_option("--jobs", sweep_opts.jobs,
                     "local: runs at a time (each pinned to one thread)");
  sweepc->add_option("--backend", sweep_opts.backend, "local (default) | slurm")
      ->check(CLI::IsMember({"local", "slurm"}));
  sweepc->add_option("--partition", sweep_opts.partition, "slurm: sbatch --partition");
  sweepc->add_option("--time", sweep_opts.time, "slurm: sbatch --time, e.g. 04:00:00");
  sweepc
      ->add_option("--cpus-per-task", sweep_opts.cpus_per_task,
                   "slurm: sbatch --cpus-per-task (and the run's BLAS threads)")
      ->check(CLI::PositiveNumber);
  sweepc->add_option("--mem", sweep_opts.mem, "slurm: sbatch --mem, e.g. 8G");
  sweepc->add_option("--sbatch-arg", sweep_opts.sbatch_args,
                     "slurm: a further sbatch argument, e.g. --sbatch-arg=--qos=long (repeatable)");
  sweepc
      ->add_option("--signal-grace", sweep_opts.signal_grace,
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

  auto* bhrac = bench->add_subcommand(
      "hrac", "HRAC's adjacency training by cell count and its manager update, with their parts");
  cli::BenchHracOptions bhrac_opts;
  bhrac->add_option("config", bhrac_opts.config, "config file (default configs/antmaze_hrac.yaml)");
  bhrac->add_option("--cells", bhrac_opts.cells, "cell counts, e.g. 200,650,1500")->delimiter(',');
  bhrac->add_option("--epochs", bhrac_opts.epochs, "adjacency epochs timed per cell count");
  bhrac->add_option("--updates", bhrac_opts.updates, "manager updates timed per variant");
  bhrac->add_flag("--json", bhrac_opts.json, "print JSON");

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
  cli::DemoDistractorsDataCommand demo_dd;
  cli::DemoDistractorsCommand demo_ds;
  auto [demo_ddc, demo_dsc] =
      cli::add_distractors_commands(*app.get_subcommand("demo"), demo_dd, demo_ds);

  cli::AmigoCommand amigo_cmd;
  auto* amigoc = cli::add_amigo_command(app, amigo_cmd);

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
    if (*train) return cli::cmd_train(config, overrides, out, resume, help_config, wait_lock);
    if (*eval) {
      eval_opts.protocol = eval_protocol;
      if (!eval_actions.empty()) eval_opts.stochastic = eval_actions == "stochastic" ? 1 : 0;
      return cli::cmd_eval(eval_dir, eval_overrides, episodes, eval_hl, eval_opts, eval_json);
    }
    if (*gstats) return cli::cmd_graph_stats(graph_dir, graph_json, stats_goal, stats_grid);
    if (*gcodes) return cli::cmd_graph_codes(codes_dir, codes_json);
    if (*exportc) return cli::cmd_export(export_dir, export_out, export_ckpt);
    if (*gexport) return cli::graph_export(gx);
    if (*plotc) return cli::plot(pc);
    if (*renderc) return cli::render(render_cmd);
    if (*demo_factc) return cli::demo_factorization(demo_fact);
    if (*demo_ddc) return cli::demo_distractors_data(demo_dd);
    if (*demo_dsc) return cli::demo_distractors(demo_ds);
    if (*amigoc) return cli::amigo(amigo_cmd);
    if (*brender) return cli::bench_render(bench_render_cmd);
    if (*bhrac) return cli::bench_hrac(bhrac_opts);
    if (*bblas) return cli::bench_blas(bblas_opts, self_exe(argv[0]));
    if (*bagents)
      return cli::bench_agents(bagents_configs, bagents_warmup, bagents_steps, bagents_json);
    if (*bplan)
      return cli::bench_plan(bplan_env, bplan_sizes, bplan_graphs, bplan_queries, bplan_json);
    if (*reportc) return cli::report(rc);
    if (*comparec) return cli::compare(compare_dirs, compare_json);
    if (*sweepc) return cli::sweep(sweep_file, sweep_opts, self_exe(argv[0]));
    if (*bupdate)
      return cmd_bench_update(hidden, batch, obs_dim, goal_dim, act_dim, iters, bench_threads,
                              bench_bottleneck, bench_json);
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
