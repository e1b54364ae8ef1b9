#include "envs/vec_env.h"

#include <algorithm>

#include "core/error.h"
#include "core/rng.h"

namespace dgrl {

uint64_t VecEnv::env_seed(uint64_t seed, int index) {
  return derive_seed(seed, "vec_env/" + std::to_string(index));
}

VecEnv::VecEnv(const EnvFactory& make, const VecEnvSettings& settings)
    : auto_reset_(settings.auto_reset) {
  if (settings.num_envs < 1)
    throw Error("VecEnv: num_envs must be >= 1, got " + std::to_string(settings.num_envs));
  if (settings.num_threads < 1) {
    throw Error("VecEnv: num_threads must be >= 1 (the calling thread counts), got " +
                std::to_string(settings.num_threads));
  }
  for (int i = 0; i < settings.num_envs; ++i) {
    auto e = make(i);
    if (!e) throw Error("VecEnv: the env factory returned no env for copy " + std::to_string(i));
    if (!envs_.empty()) {
      const EnvSpec &a = envs_.front()->spec(), &b = e->spec();
      if (a.obs_dim != b.obs_dim || a.goal_dim != b.goal_dim || a.act_dim != b.act_dim) {
        throw Error("VecEnv: copy " + std::to_string(i) + " ('" + b.name +
                    "') has other dimensions than copy 0 ('" + a.name +
                    "'); every copy must be the same task");
      }
    }
    envs_.push_back(std::move(e));
  }
  const size_t n = envs_.size();
  actions_.assign(n, Vec(static_cast<size_t>(spec().act_dim)));
  obs_.resize(n);
  steps_.resize(n);
  errors_.resize(n);
  blocks_ = std::min(settings.num_threads, settings.num_envs);
  for (int b = 1; b < blocks_; ++b) threads_.emplace_back([this, b] { worker(b); });
}

VecEnv::VecEnv(const std::string& task, const EnvOptions& options, const VecEnvSettings& settings)
    : VecEnv([&](int) { return make_env(task, options); }, settings) {}

VecEnv::~VecEnv() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  start_cv_.notify_all();
  for (auto& t : threads_) t.join();
}

void VecEnv::run_block(int block, const std::function<void(int)>& job) {
  const int n = num_envs();
  const int lo = block * n / blocks_, hi = (block + 1) * n / blocks_;
  for (int i = lo; i < hi; ++i) {
    try {
      job(i);
    } catch (...) {
      errors_[static_cast<size_t>(i)] = std::current_exception();
    }
  }
}

void VecEnv::worker(int block) {
  uint64_t seen = 0;
  for (;;) {
    const std::function<void(int)>* job = nullptr;
    {
      std::unique_lock<std::mutex> lock(mu_);
      start_cv_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      job = job_;
    }
    run_block(block, *job);
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (--pending_ == 0) done_cv_.notify_one();
    }
  }
}

void VecEnv::run(const std::function<void(int)>& job) {
  std::fill(errors_.begin(), errors_.end(), nullptr);
  if (threads_.empty()) {
    run_block(0, job);
  } else {
    {
      std::lock_guard<std::mutex> lock(mu_);
      job_ = &job;
      pending_ = static_cast<int>(threads_.size());
      ++generation_;
    }
    start_cv_.notify_all();
    run_block(0, job);
    std::unique_lock<std::mutex> lock(mu_);
    done_cv_.wait(lock, [&] { return pending_ == 0; });
    job_ = nullptr;
  }
  for (const auto& e : errors_)
    if (e) std::rethrow_exception(e);
}

std::vector<GoalObs> VecEnv::reset(uint64_t seed, ResetMode mode) {
  mode_ = mode;
  run([&](int i) {
    obs_[static_cast<size_t>(i)] = envs_[static_cast<size_t>(i)]->reset(env_seed(seed, i), mode);
  });
  return obs_;
}

std::vector<GoalObs> VecEnv::reset(ResetMode mode) {
  mode_ = mode;
  run([&](int i) { obs_[static_cast<size_t>(i)] = envs_[static_cast<size_t>(i)]->reset(mode); });
  return obs_;
}

const std::vector<VecStep>& VecEnv::step(const std::vector<double>& actions) {
  const size_t act = static_cast<size_t>(spec().act_dim);
  if (actions.size() != envs_.size() * act) {
    throw Error("VecEnv: step got " + std::to_string(actions.size()) + " action values, expected " +
                std::to_string(envs_.size()) + " copies x " + std::to_string(act));
  }
  run([&](int i) {
    const size_t k = static_cast<size_t>(i);
    Vec& a = actions_[k];
    std::copy(actions.begin() + static_cast<std::ptrdiff_t>(k * act),
              actions.begin() + static_cast<std::ptrdiff_t>((k + 1) * act), a.begin());
    VecStep& s = steps_[k];
    s.result = envs_[k]->step(a);
    s.reset = auto_reset_ && (s.result.terminated || s.result.truncated);
    if (s.reset) s.reset_obs = envs_[k]->reset(mode_);
  });
  return steps_;
}

}  // namespace dgrl
