// dgrl bench agents CONFIG... : what one million env steps cost each agent on this machine.
//
// Each config trains in a scratch run directory for `warmup` random-action steps (which fill the
// replay and the manager's buffer) and then `steps` learning steps, with evaluation, graph
// rebuilds and checkpoints pushed past the end, so only the learning loop is timed: env steps,
// updates (low level, manager, adjacency network), the high level's decisions. The cost of the
// learning steps is scaled to 1M env steps (graph rebuilds and evaluations, which depend on the
// schedule, are listed apart from a full run's metrics.csv instead). Configs run one after the
// other in one process, so their ratios are measured under the same conditions.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "agent/trainer.h"
#include "cli/commands.h"
#include "core/error.h"
#include "tuning/blas.h"
#include "tuning/machine.h"

namespace dgrl::cli {

int bench_agents(const std::vector<std::string>& configs, long long warmup, long long steps,
                 bool json) {
  if (configs.empty()) throw Error("dgrl bench agents: name at least one config file");
  if (warmup < 1 || steps < 1) throw Error("command line: --warmup and --steps must be >= 1");
  namespace fs = std::filesystem;
  const fs::path scratch =
      fs::temp_directory_path() / ("dgrl_bench_agents_" + std::to_string(::getpid()));
  nlohmann::json out = nlohmann::json::array();
  const std::string blas = blas_kernels().describe(), cpu = cpu_description();
  if (!json) {
    std::printf("%s\n%s\n", cpu.c_str(), blas.c_str());
    std::printf("%-34s %9s %8s %8s %8s %8s %12s\n", "config", "steps/s", "env %", "update %",
                "plan %", "other %", "h per 1M");
  }
  for (size_t i = 0; i < configs.size(); ++i) {
    const std::vector<std::string> overrides = {
        "train.warmup_steps=" + std::to_string(warmup),
        "total_steps=" + std::to_string(warmup + steps),
        "train.eval_interval=" + std::to_string(10 * (warmup + steps)),
        "train.checkpoint_interval=" + std::to_string(10 * (warmup + steps)),
        "train.graph_interval=" + std::to_string(warmup),  // one rebuild, at the warm-up's end
        "train.final_eval_episodes=1"};
    RunConfig cfg = load_config(configs[i], overrides);
    const std::string dir = (scratch / std::to_string(i)).string();
    fs::remove_all(dir);
    TimeSplit at_warmup, end;
    {
      Trainer t(cfg, dir);
      t.run(/*stop_after_steps=*/warmup);
      at_warmup = t.time_split();
    }
    {
      auto t = Trainer::resume(dir);
      t->run(/*stop_after_steps=*/steps);
      end = t->time_split();
    }
    fs::remove_all(dir);
    // the learning steps only (the resumed run restored the warm-up's split)
    const double env = end.env - at_warmup.env, upd = end.update - at_warmup.update,
                 plan = end.plan - at_warmup.plan,
                 total = (end.total - at_warmup.total) - (end.graph - at_warmup.graph) -
                         (end.eval - at_warmup.eval);
    const double other = std::max(0.0, total - env - upd - plan);
    const double per_step = total / steps;
    const std::string name = fs::path(configs[i]).filename().string();
    if (json) {
      out.push_back({{"config", configs[i]},
                     {"learning_steps", steps},
                     {"steps_per_s", 1.0 / per_step},
                     {"seconds", total},
                     {"env_s", env},
                     {"update_s", upd},
                     {"plan_s", plan},
                     {"other_s", other},
                     {"hours_per_1M_steps", per_step * 1e6 / 3600},
                     {"blas", blas},
                     {"cpu", cpu}});
    } else {
      std::printf("%-34s %9.1f %8.1f %8.1f %8.1f %8.1f %12.2f\n", name.c_str(), 1.0 / per_step,
                  100 * env / total, 100 * upd / total, 100 * plan / total, 100 * other / total,
                  per_step * 1e6 / 3600);
      std::fflush(stdout);
    }
  }
  fs::remove_all(scratch);
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace dgrl::cli
