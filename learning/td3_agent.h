#pragma once
// TD3Agent (algo "td3"): goal-conditioned TD3 (twin critics, target policy smoothing, delayed
// actor) on z_q of the goal, or on the normalized goal without the bottleneck (TD3+HER).
// Pimpl: the torch types stay in td3_agent.cpp.
#include <memory>
#include <string>
#include <vector>

#include "learning/low_level.h"

namespace dgrl {

class TD3Agent final : public LowLevelAgent {
 public:
  TD3Agent(const EnvSpec& spec, const LowLevelSettings& settings, uint64_t seed);
  ~TD3Agent() override;
  TD3Agent(const TD3Agent&) = delete;
  TD3Agent& operator=(const TD3Agent&) = delete;

  const LowLevelSettings& settings() const override;
  void act(const double* obs, const Subgoal& subgoal, double* action) const override;
  void act_batch(const float* obs, const float* goals, int n, float* actions) const override;
  void encode_batch(const double* goals, int n, std::vector<CodeTuple>* out) const override;
  Vec decode(const CodeTuple& code) const override;
  void distance_batch(const float* obs, const float* goals, int n, float* out) const override;
  UpdateStats update(const Batch& batch, Rng& rng) override;
  VQStats vq_stats() const override;
  long long updates() const override;
  std::string save() const override;
  std::string save_policy() const override;
  void load(const std::string& bytes, const std::string& source) override;

 private:
  std::string archive(bool policy_only) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgrl
