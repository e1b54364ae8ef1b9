#pragma once
// TD3Agent (algo "td3"): goal-conditioned TD3 (twin critics, target policy smoothing, delayed
// actor) on z_q of the goal, or on the normalized goal without the bottleneck (TD3+HER).
// Pimpl: the torch types stay in td3_agent.cpp; what it shares with RISAgent (goal features,
// actor-critic bookkeeping, archive) is ActorCriticAgent's (learning/actor_critic_agent.h).
#include <memory>
#include <string>

#include "learning/actor_critic_agent.h"

namespace dgrl {

// Not final: the tests pair a learner with its quantizer in one object.
class TD3Agent : public ActorCriticAgent {
 public:
  // over the agent's quantizer, which must outlive it (ActorCriticAgent::Parts)
  TD3Agent(const EnvSpec& spec, const LowLevelSettings& settings, GoalQuantizer& quantizer);
  ~TD3Agent() override;

  void act(const double* obs, const Subgoal& subgoal, double* action) const override;
  void act_batch(const float* obs, const float* goals, int n, float* actions) const override;
  void distance_batch(const float* obs, const float* goals, int n, float* out) const override;
  UpdateStats update(const Batch& batch, Rng& rng) override;

 private:
  Parts& parts() const override;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgrl
