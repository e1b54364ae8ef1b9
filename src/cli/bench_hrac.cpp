// dgrl bench hrac [CONFIG] : what HRAC's manager costs at the sizes a long run reaches.
//
// A faithful HRAC run (configs/antmaze_hrac.yaml) slows down as it trains: every adj_interval
// training states it retrains the adjacency network for adj_epochs epochs over every pair of
// the cells seen so far, and the cells grow to adj_max_cells. This times, outside any training
// loop, one adjacency epoch at each cell count asked for (cells laid out as a square grid and
// visited by one snake-shaped trajectory, so that neighbours are adjacent), and one manager
// update with and without its parts (HIRO's off-policy correction, the adjacency constraint).
// Beside them it prints the floor of one adjacency Adam step: its matrix products alone, each
// timed on this CPU's sgemm at its own shape (bench/results/hrac_cost.md).
#include <dlfcn.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "agent/settings.h"
#include "cli/commands.h"
#include "core/error.h"
#include "core/rng.h"
#include "envs/registry.h"
#include "learning/hrac.h"
#include "learning/low_level.h"
#include "tuning/blas.h"
#include "tuning/machine.h"

namespace dgrl::cli {
namespace {

double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double wall_now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// n cells of a square grid of side ceil(sqrt(n)) in adj_cell units, visited in a snake: one
// trajectory of n achieved goals at the cells' centres, offset to the goal space's low corner.
std::vector<double> snake(const EnvSpec& spec, double cell, int n) {
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  std::vector<double> out;
  for (int i = 0; i < n; ++i) {
    const int row = i / side, col = row % 2 == 0 ? i % side : side - 1 - i % side;
    out.push_back(spec.goal_low[0] + cell * col);
    out.push_back(spec.goal_low[1] + cell * row);
    for (int d = 2; d < spec.goal_dim; ++d) out.push_back(spec.goal_low[d]);
  }
  return out;
}

using Sgemm = void (*)(const char*, const char*, const int*, const int*, const int*, const float*,
                       const float*, const int*, const float*, const int*, const float*, float*,
                       const int*);

// CPU seconds of one column-major product C(m x n) = op(A) op(B), k deep, at the best of
// several repetitions' mean
double sgemm_seconds(Sgemm sgemm, char ta, char tb, int m, int n, int k) {
  const int lda = ta == 'N' ? m : k, ldb = tb == 'N' ? k : n;
  std::vector<float> a(static_cast<size_t>(m) * k, 0.5f), b(static_cast<size_t>(k) * n, 0.25f),
      c(static_cast<size_t>(m) * n);
  const float one = 1, zero = 0;
  double best = 1e300;
  for (int round = 0; round < 5; ++round) {
    const int reps = 200;
    const double t0 = cpu_now();
    for (int r = 0; r < reps; ++r)
      sgemm(&ta, &tb, &m, &n, &k, &one, a.data(), &lda, b.data(), &ldb, &zero, c.data(), &m);
    best = std::min(best, (cpu_now() - t0) / reps);
  }
  return best;
}

struct Floor {
  double flop = 0;     // of one adjacency Adam step's matrix products
  double seconds = 0;  // those products timed on sgemm
};

// One adjacency step: psi forward on both sides of `rows` pairs, backward through both (weight
// gradients for every layer, input gradients for all but the first), as libtorch's Linear
// issues them (forward W^T X^T "TN", input gradient "NN", weight gradient "NT").
Floor adjacency_floor(const HRACSettings& h, int goal_dim) {
  Floor f;
  auto sgemm = reinterpret_cast<Sgemm>(dlsym(RTLD_DEFAULT, "sgemm_"));
  if (!sgemm) return f;
  const std::vector<int> widths = {goal_dim, h.adj_hidden, h.adj_hidden, h.adj_hidden,
                                   h.adj_embedding};
  const int rows = h.adj_batch;
  for (size_t l = 0; l + 1 < widths.size(); ++l) {
    const int in = widths[l], out = widths[l + 1];
    double t = sgemm_seconds(sgemm, 'T', 'N', out, rows, in) +
               sgemm_seconds(sgemm, 'N', 'T', in, out, rows);
    double flop = 2.0 * 2 * rows * in * out;
    if (l > 0) {
      t += sgemm_seconds(sgemm, 'N', 'N', in, rows, out);
      flop += 2.0 * rows * in * out;
    }
    f.seconds += 2 * t;  // both sides of the pairs
    f.flop += 2 * flop;
  }
  return f;
}

ManagerSegment random_segment(const EnvSpec& spec, int k, Rng& rng) {
  ManagerSegment s;
  s.steps = k;
  auto obs = [&] {
    Vec o(spec.obs_dim);
    for (int i = 0; i < spec.obs_dim; ++i)
      o[i] = spec.obs_offset[i] + spec.obs_scale[i] * rng.uniform(-1, 1);
    return o;
  };
  auto goal = [&] {
    Vec g(spec.goal_dim);
    for (int i = 0; i < spec.goal_dim; ++i) g[i] = rng.uniform(spec.goal_low[i], spec.goal_high[i]);
    return g;
  };
  s.obs0 = obs();
  s.goal = goal();
  s.ag0 = goal();
  s.ag_end = goal();
  s.subgoal.assign(spec.goal_dim, 1.0);
  s.obs_end = obs();
  for (int t = 0; t < k; ++t) {
    const Vec o = obs();
    s.obs.insert(s.obs.end(), o.begin(), o.end());
    for (int j = 0; j < spec.act_dim; ++j) s.actions.push_back(rng.uniform(-1, 1));
  }
  s.reward = -rng.uniform(0, 20);
  return s;
}

}  // namespace

int bench_hrac(const BenchHracOptions& o) {
  if (o.epochs < 1 || o.updates < 1)
    throw Error("command line: --epochs and --updates must be >= 1");
  RunConfig cfg = load_config(o.config, {});
  EnvOptions eo;
  eo.maze_file = cfg.maze_file;
  eo.protocol = cfg.env_protocol;
  const EnvSpec spec = make_env(cfg.env, eo)->spec();
  const HRACSettings& h = cfg.hrac;
  const std::string blas = blas_kernels().describe(), cpu = cpu_description();
  nlohmann::json out = {{"config", o.config}, {"cpu", cpu}, {"blas", blas}};
  const Floor fl = adjacency_floor(h, spec.goal_dim);
  out["adjacency_step_floor"] = {{"flop", fl.flop}, {"sgemm_s", fl.seconds}};
  if (!o.json) {
    std::printf(
        "%s\n%s\n%s: adjacency network %d -> 3 x %d -> %d, batch %d, %d epochs per "
        "training\nfloor of one Adam step: %.1f MFLOP of products, %.3f ms on sgemm "
        "(%.1f GFLOP/s)\n",
        cpu.c_str(), blas.c_str(), o.config.c_str(), spec.goal_dim, h.adj_hidden, h.adj_embedding,
        h.adj_batch, h.adj_epochs, fl.flop / 1e6, 1e3 * fl.seconds,
        fl.flop / std::max(fl.seconds, 1e-12) / 1e9);
    std::printf("%7s %10s %12s %12s %14s %14s %12s\n", "cells", "steps/ep", "ms/step", "cpu ms/st",
                "s/epoch", "s/training", "floor s/tr");
  }
  for (int n : o.cells) {
    if (n < 2 || n > h.adj_max_cells)
      throw Error("--cells: each between 2 and hrac.adj_max_cells (" +
                  std::to_string(h.adj_max_cells) + ")");
    HRACSettings hs = h;
    hs.adj_epochs = o.epochs;
    HRACManager m(spec, hs, 0);
    m.add_trajectory(snake(spec, h.adj_cell, n), n);
    Rng rng(1);
    const double w0 = wall_now(), c0 = cpu_now();
    const ManagerStats st = m.train_adjacency(rng);
    const double wall = wall_now() - w0, cpu_s = cpu_now() - c0;
    if (!st.nonfinite.empty()) throw Error("dgrl bench hrac: " + st.nonfinite);
    const long long pairs =
        h.adj_pairs_per_epoch > 0 ? h.adj_pairs_per_epoch : static_cast<long long>(n) * (n - 1) / 2;
    const long long steps = (pairs + h.adj_batch - 1) / h.adj_batch;
    const double per_step = wall / (steps * o.epochs),
                 per_training = per_step * steps * h.adj_epochs;
    const double floor_training = fl.seconds * steps * h.adj_epochs;
    out["adjacency"].push_back({{"cells", n},
                                {"steps_per_epoch", steps},
                                {"epochs_timed", o.epochs},
                                {"wall_s", wall},
                                {"cpu_s", cpu_s},
                                {"ms_per_step", 1e3 * per_step},
                                {"s_per_training", per_training},
                                {"floor_s_per_training", floor_training},
                                {"loss", st.adjacency_loss}});
    if (!o.json) {
      std::printf("%7d %10lld %12.3f %12.3f %14.2f %14.1f %12.1f\n", n, steps, 1e3 * per_step,
                  1e3 * cpu_s / (steps * o.epochs), per_step * steps, per_training, floor_training);
      std::fflush(stdout);
    }
  }
  // one manager update, whole and without each of its parts
  struct Variant {
    const char* name;
    bool correction, adjacency;
  };
  auto quantizer = make_goal_quantizer(spec, cfg.low.vq, 0);
  auto low = make_low_level(spec, cfg.low, *quantizer);
  for (const Variant& v :
       {Variant{"full", h.correction, h.adjacency}, Variant{"no_correction", false, h.adjacency},
        Variant{"no_adjacency", h.correction, false}}) {
    HRACSettings hs = h;
    hs.correction = v.correction;
    hs.adjacency = v.adjacency;
    HRACManager m(spec, hs, 0);
    Rng rng(2);
    for (int i = 0; i < 4 * h.batch_size; ++i) m.add_segment(random_segment(spec, h.k, rng));
    for (int i = 0; i < 3; ++i) m.update(*low, rng);  // warm-up
    const double w0 = wall_now(), c0 = cpu_now();
    for (int i = 0; i < o.updates; ++i) m.update(*low, rng);
    const double wall = (wall_now() - w0) / o.updates, cpu_s = (cpu_now() - c0) / o.updates;
    out["manager_update"][v.name] = {{"ms", 1e3 * wall}, {"cpu_ms", 1e3 * cpu_s}};
    if (!o.json)
      std::printf("manager update %-14s %8.2f ms (cpu %.2f ms), %d updates\n", v.name, 1e3 * wall,
                  1e3 * cpu_s, o.updates);
  }
  if (o.json) std::cout << out.dump(2) << "\n";
  return 0;
}

}  // namespace dgrl::cli
