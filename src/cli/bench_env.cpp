// dgrl bench env: env steps/s under random actions against raw mj_step on the same generated
// model (measured in the same run, so the ratio survives a noisy machine), and VecEnv scaling.
// The grid tasks have no physics: they get the env and VecEnv rates only.
#include <mujoco/mujoco.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/error.h"
#include "core/rng.h"
#include "envs/mujoco_env.h"
#include "envs/registry.h"
#include "envs/vec_env.h"

namespace dgrl::cli {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A uniform random action into a[0..act_dim): an action index for a discrete env
// (EnvSpec::num_actions), else every component in [-1, 1].
void random_action(const EnvSpec& s, Rng& rng, double* a) {
  if (s.num_actions > 0) {
    a[0] = static_cast<double>(rng.index(s.num_actions));
    return;
  }
  for (int k = 0; k < s.act_dim; ++k) a[k] = rng.uniform(-1.0, 1.0);
}

// env steps/s of one env under uniform random actions, resets included
double env_rate(GoalEnv& env, long long steps) {
  Rng rng(0);
  Vec a(env.spec().act_dim);
  env.reset(0, ResetMode::kTrain);
  auto t0 = Clock::now();
  for (long long i = 0; i < steps; ++i) {
    random_action(env.spec(), rng, a.data());
    StepResult r = env.step(a);
    if (r.terminated || r.truncated) env.reset(ResetMode::kTrain);
  }
  return steps / since(t0);
}

// The physics alone: the same number of env steps as bare mj_step calls (frame skip each, random
// controls) on the env's own model and data, from the env's own reset states (so contacts, and
// with them the cost, are alike), timing only the mj_step calls.
double raw_rate(GoalEnv& env, MujocoEnv& mj, long long steps) {
  const mjModel* m = mj.model();
  mjData* d = mj.data();
  const int skip = std::max(1, static_cast<int>(std::lround(mj.dt() / m->opt.timestep)));
  const int episode = env.spec().max_episode_steps;
  Rng rng(0);
  env.reset(0, ResetMode::kTrain);
  double seconds = 0;
  for (long long i = 0; i < steps; ++i) {
    for (int k = 0; k < m->nu; ++k) d->ctrl[k] = rng.uniform(-1.0, 1.0);
    auto t0 = Clock::now();
    for (int s = 0; s < skip; ++s) mj_step(m, d);
    seconds += since(t0);
    if ((i + 1) % episode == 0) env.reset(ResetMode::kTrain);
  }
  return steps / seconds;
}

double vec_rate(const std::string& name, int n, int threads, long long steps) {
  VecEnvSettings s;
  s.num_envs = n;
  s.num_threads = threads;
  VecEnv v(name, {}, s);
  Rng rng(0);
  std::vector<double> a(static_cast<size_t>(n) * v.spec().act_dim);
  v.reset(0, ResetMode::kTrain);
  const long long rounds = std::max(1LL, steps / n);
  auto t0 = Clock::now();
  for (long long i = 0; i < rounds; ++i) {
    for (int e = 0; e < n; ++e) random_action(v.spec(), rng, a.data() + e * v.spec().act_dim);
    v.step(a);
  }
  return rounds * n / since(t0);
}

}  // namespace

int bench_env(const std::string& name, long long steps, const std::vector<int>& vec_sizes,
              bool json) {
  if (steps <= 0) throw Error("command line: --steps must be > 0");
  for (int n : vec_sizes)
    if (n < 1) throw Error("command line: --vec sizes must be >= 1");
  auto env = make_env(name);
  nlohmann::json j = {{"env", name}, {"steps", steps}, {"policy", "uniform random"}};
  // env and raw interleaved, best of 3 each: a busy machine slows both alike, and the best of
  // several runs is the least disturbed
  auto* mj = dynamic_cast<MujocoEnv*>(env.get());
  double rate = 0, raw = 0;
  for (int rep = 0; rep < 3; ++rep) {
    rate = std::max(rate, env_rate(*env, steps));
    if (mj) raw = std::max(raw, raw_rate(*env, *mj, steps));
  }
  j["env_steps_per_s"] = rate;
  j["repeats"] = 3;
  if (mj) {
    j["raw_mj_step_env_steps_per_s"] = raw;
    j["ratio_to_raw"] = rate / raw;
  }
  nlohmann::json vec = nlohmann::json::array();
  double base = 0;
  for (int n : vec_sizes)
    for (int threads : {1, 2}) {
      if (threads > n) continue;
      double r = 0;
      for (int rep = 0; rep < 3; ++rep) r = std::max(r, vec_rate(name, n, threads, steps));
      if (n == vec_sizes.front() && threads == 1) base = r;
      vec.push_back({{"num_envs", n},
                     {"threads", threads},
                     {"env_steps_per_s", r},
                     {"speedup_vs_first", base > 0 ? r / base : 1.0}});
    }
  if (!vec.empty()) j["vec_env"] = vec;
  if (json) {
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s: %.0f env steps/s", name.c_str(), rate);
    if (j.contains("ratio_to_raw"))
      std::printf(" (raw mj_step %.0f, ratio %.3f)", j["raw_mj_step_env_steps_per_s"].get<double>(),
                  j["ratio_to_raw"].get<double>());
    std::printf("\n");
    for (const auto& v : vec)
      std::printf("  VecEnv %d envs x %d threads: %.0f env steps/s (x%.2f)\n",
                  v["num_envs"].get<int>(), v["threads"].get<int>(),
                  v["env_steps_per_s"].get<double>(), v["speedup_vs_first"].get<double>());
  }
  return 0;
}

}  // namespace dgrl::cli
