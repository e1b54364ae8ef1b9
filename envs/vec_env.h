#pragma once
// VecEnv: N copies of a goal env stepped in parallel on a small persistent thread pool.
//
// Determinism: copy i is seeded with env_seed(seed, i), a function of the base seed and the
// index only, and copies share no state, so every copy's trajectory is bitwise the same for any
// thread count (threads only decide which copies run where). Copies are split into contiguous
// blocks, one per thread; the calling thread steps the first block, so num_threads = 1 uses no
// extra thread at all. Workers are created once and wait on a condition variable between calls.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/goal_env.h"
#include "envs/registry.h"

namespace dgrl {

struct VecEnvSettings {
  int num_envs = 1;     // copies, >= 1
  int num_threads = 1;  // threads stepping them, the caller included; >= 1, clamped to num_envs
  // An episode that ends (terminated or truncated) restarts inside step(), in the mode of the last
  // reset(), continuing that copy's own stream.
  bool auto_reset = true;
};

// One copy's outcome of VecEnv::step().
struct VecStep {
  StepResult result;   // the transition; result.obs is the episode's last observation if it ended
  bool reset = false;  // auto_reset restarted the copy after this step
  GoalObs reset_obs;   // the new episode's first observation (only when reset)
  // The observation to act on next.
  const GoalObs& next_obs() const { return reset ? reset_obs : result.obs; }
};

// Builds copy `index` (0-based); must return a non-null env.
using EnvFactory = std::function<std::unique_ptr<GoalEnv>(int index)>;

class VecEnv {
 public:
  // Builds the copies on the calling thread, then starts num_threads - 1 workers. Throws
  // dgrl::Error for bad settings, a null env, or copies whose dimensions differ.
  VecEnv(const EnvFactory& make, const VecEnvSettings& settings);
  // make_env(task, options) for every copy.
  VecEnv(const std::string& task, const EnvOptions& options, const VecEnvSettings& settings);
  ~VecEnv();  // stops and joins the workers
  VecEnv(const VecEnv&) = delete;
  VecEnv& operator=(const VecEnv&) = delete;

  int num_envs() const { return static_cast<int>(envs_.size()); }
  int num_threads() const { return static_cast<int>(threads_.size()) + 1; }
  const EnvSpec& spec() const { return envs_.front()->spec(); }
  GoalEnv& env(int i) { return *envs_.at(static_cast<size_t>(i)); }

  // Seed of copy `index` under base seed `seed`.
  static uint64_t env_seed(uint64_t seed, int index);
  // Reseeds copy i with env_seed(seed, i) and resets every copy; `mode` is kept for auto resets.
  std::vector<GoalObs> reset(uint64_t seed, ResetMode mode);
  // Resets every copy, continuing their streams.
  std::vector<GoalObs> reset(ResetMode mode);
  // actions: num_envs rows of act_dim values, row-major. Throws dgrl::Error on a wrong size; an
  // exception thrown by a copy is rethrown here (the lowest-index copy's, whatever the thread
  // count), after every copy has finished its step.
  const std::vector<VecStep>& step(const std::vector<double>& actions);

 private:
  // Calls job(i) for every copy, split over the threads, and waits for all of them.
  void run(const std::function<void(int)>& job);
  void run_block(int block, const std::function<void(int)>& job);
  void worker(int block);

  std::vector<std::unique_ptr<GoalEnv>> envs_;
  bool auto_reset_ = true;
  ResetMode mode_ = ResetMode::kTrain;
  std::vector<Vec> actions_;  // per copy, reused
  std::vector<GoalObs> obs_;  // reset() results, reused
  std::vector<VecStep> steps_;
  std::vector<std::exception_ptr> errors_;  // per copy, for the current run()
  int blocks_ = 1;

  std::vector<std::thread> threads_;
  std::mutex mu_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int)>* job_ = nullptr;
  uint64_t generation_ = 0;  // bumped per run(); workers wait for a new value
  int pending_ = 0;          // workers still running the current job
  bool stop_ = false;
};

}  // namespace dgrl
