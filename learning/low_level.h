#pragma once
// The DGRL low level: a goal-conditioned TD3 (twin critics, target policy smoothing, delayed actor)
// whose goal input is the quantized embedding z_q of the goal (bottleneck = true), or the
// normalized goal itself (bottleneck = false: the plain TD3+HER baseline). The goal encoder and
// FactorizedVQ are trained as an autoencoder (reconstruction + commitment loss) on the goals of
// each batch, and optionally through the critic (VQSettings::critic_grad).
// Torch-free facade (pimpl): callers pass plain arrays in world units.
#include <memory>
#include <string>
#include <vector>

#include "core/code_tuple.h"
#include "core/goal_env.h"
#include "core/rng.h"
#include "learning/replay_buffer.h"
#include "learning/settings.h"

namespace dgrl {

struct LowLevelSettings {
  bool bottleneck = true;       // condition the policy on z_q (DGRL) rather than the raw goal
  bool train_quantizer = true;  // train encoder + VQ in update(); must be true when bottleneck
  TD3Settings td3;
  VQSettings vq;
};

// What the low level is asked to reach.
struct Subgoal {
  bool is_code = false;  // true: reach the region of `code`; false: reach `goal`
  CodeTuple code;
  Vec goal;  // goal_dim, world units (for codes: the code's prototype)
};

struct UpdateStats {
  double critic_loss = 0;
  double actor_loss = 0;  // last actor loss (updated every policy_delay)
  double q_mean = 0;
  double vq_commit = 0;
  double vq_recon = 0;
  int restarted_codes = 0;
  // Empty when the update was applied. Otherwise names the first non-finite quantity found
  // ("critic loss", "critic gradient", "actor gradient", ...): the optimizer steps it guarded
  // were skipped, so the networks hold their last finite values.
  std::string nonfinite;
};

struct VQStats {
  std::vector<int> used_codes;     // per group
  std::vector<double> perplexity;  // per group
};

class LowLevelAgent {
 public:
  LowLevelAgent(const EnvSpec& spec, const LowLevelSettings& settings, uint64_t seed);
  ~LowLevelAgent();
  LowLevelAgent(const LowLevelAgent&) = delete;
  LowLevelAgent& operator=(const LowLevelAgent&) = delete;

  const LowLevelSettings& settings() const;
  // Deterministic action in [-1, 1]^act_dim for a raw observation and a subgoal.
  void act(const double* obs, const Subgoal& subgoal, double* action) const;
  // Code tuple of one goal / of n goals (row-major n x goal_dim). Needs bottleneck or a trained
  // quantizer; the quantizer is always trained, so this works for both settings.
  CodeTuple encode(const double* goal) const;
  void encode_batch(const double* goals, int n, std::vector<CodeTuple>* out) const;
  // Decoder's goal-space prototype of a code tuple (world units).
  Vec decode(const CodeTuple& code) const;
  // One TD3 + VQ update on a sampled batch.
  UpdateStats update(const Batch& batch, Rng& rng);
  VQStats vq_stats() const;
  long long updates() const;

  // Exact learner state (networks, target networks, optimizer moments, codebooks, counters).
  // Optimizer options (learning rates) come from the settings, which the run directory keeps,
  // since libtorch does not restore them from an archive.
  std::string save() const;
  void load(const std::string& bytes, const std::string& source);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgrl
