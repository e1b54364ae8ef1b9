// dgrl bench blas: which of OpenBLAS's kernel sets runs dgrl's products fastest on this CPU.
//
// OpenBLAS chooses its kernels from the CPU's family and model when it is loaded, so each set is
// timed in a child process started with OPENBLAS_CORETYPE naming it. The newest set is not always
// the fastest (tuning/blas.h), and a wrong guess costs a training run its speed for days, so the
// sets are measured rather than ranked by generation. Nothing switches by itself: the fastest set
// is printed for the user (or experiments/scripts/lanes.sh) to put in OPENBLAS_CORETYPE, since the
// kernels also change a run's numbers in their last bits.
#include <dlfcn.h>
#include <sys/wait.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "cli/commands.h"
#include "core/error.h"
#include "core/rng.h"
#include "learning/low_level.h"
#include "learning/td3_agent.h"
#include "tuning/blas.h"

namespace dgrl::cli {
namespace {

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

double td3_update_seconds(const UpdateShape& shape, int iters, bool cpu_time) {
  EnvSpec spec;
  spec.name = "bench";
  spec.obs_dim = shape.obs_dim;
  spec.goal_dim = shape.goal_dim;
  spec.act_dim = shape.act_dim;
  spec.obs_scale.assign(shape.obs_dim, 1.0);
  spec.obs_offset.assign(shape.obs_dim, 0.0);
  spec.goal_low.assign(shape.goal_dim, -1.0);
  spec.goal_high.assign(shape.goal_dim, 1.0);
  spec.max_episode_steps = 100;
  LowLevelSettings s;
  s.bottleneck = shape.bottleneck;
  s.train_quantizer = shape.bottleneck;
  s.actor_critic.hidden = shape.hidden;
  s.actor_critic.batch_size = shape.batch;
  auto quantizer = make_goal_quantizer(spec, s.vq, 0);
  TD3Agent agent(spec, s, *quantizer);
  Rng rng(0);
  Batch b;
  b.n = shape.batch;
  auto fill = [&](std::vector<float>& v, size_t n) {
    v.resize(n);
    for (auto& x : v) x = static_cast<float>(rng.uniform(-1, 1));
  };
  const auto rows = static_cast<size_t>(shape.batch);
  fill(b.obs, rows * shape.obs_dim);
  fill(b.next_obs, rows * shape.obs_dim);
  fill(b.goal, rows * shape.goal_dim);
  fill(b.action, rows * shape.act_dim);
  fill(b.reward, rows);
  for (int i = 0; i < std::min(iters, 20); ++i) agent.update(b, rng);  // warm-up
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = thread_cpu_seconds();
  for (int i = 0; i < iters; ++i) agent.update(b, rng);
  if (cpu_time) return thread_cpu_seconds() - c0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

namespace {

// The Fortran sgemm that libtorch calls for float matrix products (column-major).
using Sgemm = void (*)(const char*, const char*, const int*, const int*, const int*, const float*,
                       const float*, const int*, const float*, const int*, const float*, float*,
                       const int*);

// libtorch's products for a 300-300 linear layer, in column-major terms: the forward pass
// (W^T X^T, "TN"; 1024 rows is HRAC's off-policy correction chunk) and the two backward ones.
struct Product {
  const char* name;
  char ta, tb;
  int m, n, k;
};
constexpr std::array<Product, 4> kProducts = {{{"fwd_128", 'T', 'N', 300, 128, 300},
                                               {"fwd_1024", 'T', 'N', 300, 1024, 300},
                                               {"bwd_input", 'N', 'N', 300, 128, 300},
                                               {"bwd_weight", 'N', 'T', 300, 300, 128}}};

// GFLOP/s of one product over ~`seconds` of CPU time, and its largest error (relative to the
// largest entry) against a double-precision sum over the first 8 columns.
std::pair<double, double> time_product(Sgemm sgemm, const Product& p, double seconds) {
  const int lda = p.ta == 'N' ? p.m : p.k, ldb = p.tb == 'N' ? p.k : p.n;
  std::vector<float> a(static_cast<size_t>(p.m) * p.k), b(static_cast<size_t>(p.k) * p.n),
      c(static_cast<size_t>(p.m) * p.n);
  Rng rng(1);
  for (auto& x : a) x = static_cast<float>(rng.uniform(-1, 1));
  for (auto& x : b) x = static_cast<float>(rng.uniform(-1, 1));
  const float one = 1, zero = 0;
  auto call = [&] {
    sgemm(&p.ta, &p.tb, &p.m, &p.n, &p.k, &one, a.data(), &lda, b.data(), &ldb, &zero, c.data(),
          &p.m);
  };
  call();  // warm-up, and the result checked below
  double err = 0, scale = 1;
  for (int j = 0; j < std::min(8, p.n); ++j)
    for (int i = 0; i < p.m; ++i) {
      double sum = 0;
      for (int q = 0; q < p.k; ++q) {
        const double x =
            p.ta == 'N' ? a[i + static_cast<size_t>(q) * lda] : a[q + static_cast<size_t>(i) * lda];
        const double y =
            p.tb == 'N' ? b[q + static_cast<size_t>(j) * ldb] : b[j + static_cast<size_t>(q) * ldb];
        sum += x * y;
      }
      err = std::max(err, std::abs(sum - c[i + static_cast<size_t>(j) * p.m]));
      scale = std::max(scale, std::abs(sum));
    }
  long reps = 0;
  const double t0 = thread_cpu_seconds();
  double t = 0;
  do {
    call();
    ++reps;
    t = thread_cpu_seconds() - t0;
  } while (t < seconds || reps < 3);
  return {2.0 * p.m * p.n * p.k * reps / t / 1e9, err / scale};
}

int child(const BenchBlasOptions& o) {
  auto sgemm = reinterpret_cast<Sgemm>(dlsym(RTLD_DEFAULT, "sgemm_"));
  if (!sgemm) throw Error("dgrl bench blas: no sgemm_ in this process (libtorch's BLAS)");
  nlohmann::json j = {{"core", blas_kernels().core}};
  double worst = 0;
  for (const Product& p : kProducts) {
    auto [gflops, err] = time_product(sgemm, p, o.seconds);
    j["gflops"][p.name] = gflops;
    worst = std::max(worst, err);
  }
  j["max_rel_error"] = worst;
  j["td3_updates_per_s"] = o.update_iters / td3_update_seconds({}, o.update_iters, true);
  std::cout << j.dump() << std::endl;
  return 0;
}

// One kernel set timed in a child process; its JSON, or {"core", "error"} when it failed.
nlohmann::json time_core(const std::string& core, const BenchBlasOptions& o,
                         const std::string& exe) {
  char args[96];
  std::snprintf(args, sizeof(args), " bench blas --child --seconds %.3f --update-iters %d",
                o.seconds, o.update_iters);
  // OPENBLAS_VERBOSE off: a name OpenBLAS does not know is then told by the core it reports
  const std::string cmd = "env -u OPENBLAS_VERBOSE OPENBLAS_CORETYPE=" + core +
                          " OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 '" + exe + "'" + args +
                          " 2>&1";
  FILE* f = popen(cmd.c_str(), "r");
  if (!f) return {{"core", core}, {"error", "could not start a child process"}};
  std::string out;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), f)) > 0) out.append(buf.data(), n);
  const int status = pclose(f);
  const size_t at = out.rfind("\n{", out.size() >= 2 ? out.size() - 2 : 0);
  const std::string last = out.substr(at == std::string::npos ? 0 : at + 1);
  if (status != 0 || last.empty() || last[0] != '{') {
    std::string why = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                                          : "exit " + std::to_string(WEXITSTATUS(status));
    return {{"core", core}, {"error", why}};
  }
  nlohmann::json j = nlohmann::json::parse(last);
  if (!same_core(j.value("core", ""), core))
    return {{"core", core}, {"error", "OpenBLAS ran " + j.value("core", "?") + " instead"}};
  j["core"] = core;
  return j;
}

}  // namespace

int bench_blas(const BenchBlasOptions& o, const std::string& self_exe) {
  if (!(o.seconds > 0) || o.update_iters < 1 || o.rounds < 1)
    throw Error("command line: --seconds must be > 0, --update-iters and --rounds >= 1");
  if (o.child) return child(o);
  const BlasKernels in_use = blas_kernels();
  if (in_use.library != "OpenBLAS")
    throw Error("dgrl bench blas: libtorch's BLAS is not OpenBLAS, whose kernel sets it times");
  std::vector<std::string> cores = runnable_cores();
  const bool listed = std::any_of(cores.begin(), cores.end(),
                                  [&](const std::string& c) { return same_core(c, in_use.core); });
  if (!listed && !in_use.core.empty()) cores.push_back(in_use.core);
  if (cores.empty()) throw Error("dgrl bench blas: this CPU runs none of OpenBLAS's x86-64 sets");

  // each set's fastest of o.rounds passes, the passes in turn forwards and backwards, so that a
  // load that comes and goes is less likely to favour whichever set ran while it was away
  std::vector<nlohmann::json> timed(cores.size());
  for (int r = 0; r < o.rounds; ++r)
    for (size_t n = 0; n < cores.size(); ++n) {
      const size_t i = r % 2 ? cores.size() - 1 - n : n;
      nlohmann::json j = time_core(cores[i], o, self_exe);
      const bool ran = !j.contains("error");
      const bool had = !timed[i].is_null() && !timed[i].contains("error");
      if (timed[i].is_null() || (ran && (!had || j["td3_updates_per_s"].get<double>() >
                                                     timed[i]["td3_updates_per_s"].get<double>())))
        timed[i] = j;
    }
  nlohmann::json sets = nlohmann::json::array();
  double base = 0, best_rate = 0;
  std::string best;
  for (size_t i = 0; i < cores.size(); ++i) {
    const std::string& core = cores[i];
    nlohmann::json j = timed[i];
    const bool ok = !j.contains("error");
    // a set whose sums are off is never the one to use, however fast
    const bool accurate = ok && j["max_rel_error"].get<double>() < 1e-4;
    if (ok && !accurate) j["error"] = "sgemm results off by more than 1e-4";
    j["in_use"] = same_core(core, in_use.core);
    if (ok && j["in_use"].get<bool>()) base = j["td3_updates_per_s"].get<double>();
    if (accurate && j["td3_updates_per_s"].get<double>() > best_rate) {
      best_rate = j["td3_updates_per_s"].get<double>();
      best = core;
    }
    sets.push_back(j);
  }
  if (best.empty()) throw Error("dgrl bench blas: no kernel set ran (see --json for why)");
  if (o.best) {
    std::printf("%s\n", best.c_str());
    return 0;
  }
  if (o.json) {
    nlohmann::json out = {{"in_use", in_use.core},
                          {"blas", in_use.describe()},
                          {"sets", sets},
                          {"best", best},
                          {"best_vs_in_use", base > 0 ? best_rate / base : 0.0}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s; one thread per kernel set, each in its own process; best of %d passes\n",
              in_use.describe().c_str(), o.rounds);
  std::printf(
      "sgemm GFLOP/s on a 300-300 layer's products and TD3 updates/s at batch 128 (DGRL), per "
      "second of CPU time\n");
  std::printf("%-12s %9s %9s %10s %11s %12s %10s %9s\n", "set", "fwd 128", "fwd 1024", "bwd input",
              "bwd weight", "max rel err", "TD3 upd/s", "x in use");
  for (const auto& j : sets) {
    std::string name = j["core"].get<std::string>() + (j["in_use"].get<bool>() ? "*" : "");
    if (!j.contains("gflops")) {
      std::printf("%-12s %s\n", name.c_str(), j["error"].get<std::string>().c_str());
      continue;
    }
    const auto& g = j["gflops"];
    const double rate = j["td3_updates_per_s"].get<double>();
    std::printf("%-12s %9.1f %9.1f %10.1f %11.1f %12.1e %10.1f %9s%s\n", name.c_str(),
                g["fwd_128"].get<double>(), g["fwd_1024"].get<double>(),
                g["bwd_input"].get<double>(), g["bwd_weight"].get<double>(),
                j["max_rel_error"].get<double>(), rate,
                base > 0 ? (std::to_string(rate / base).substr(0, 4) + "x").c_str() : "-",
                j.contains("error") ? ("  " + j["error"].get<std::string>()).c_str() : "");
  }
  std::printf("* in use. Fastest: %s", best.c_str());
  if (base > 0 && !same_core(best, in_use.core))
    std::printf(", %.2fx the TD3 updates of %s: OPENBLAS_CORETYPE=%s", best_rate / base,
                in_use.core.c_str(), best.c_str());
  std::printf("\n");
  return 0;
}

}  // namespace dgrl::cli
