#pragma once
// ActorCriticAgent: the base of the goal-conditioned actor-critic learners, TD3Agent (algo "td3")
// and RISAgent ("sac", "ris"). It answers the half of LowLevelAgent that they answer alike from
// the parts they share (ActorCriticAgent::Parts, learning/actor_critic.h: the goal features over
// the agent's quantizer, the actor and twin critics, the counters, the archive); a learner
// implements acting and its update. Torch-free, like low_level.h: each learner's Impl is its
// Parts (with what it adds of its own), and parts() hands them to this base.
#include <string>
#include <vector>

#include "learning/low_level.h"

namespace dgrl {

class ActorCriticAgent : public LowLevelAgent {
 public:
  struct Parts;  // learning/actor_critic.h

  ActorCriticAgent() = default;
  ActorCriticAgent(const ActorCriticAgent&) = delete;
  ActorCriticAgent& operator=(const ActorCriticAgent&) = delete;

  const LowLevelSettings& settings() const final;
  long long updates() const final;
  std::string save() const final;
  std::string save_policy() const final;
  void load(const std::string& bytes, const std::string& source) final;

 protected:
  // The learner's shared parts. Like a pimpl's, they are the learner's state in const members
  // too (encoding runs the encoder, which torch does not call const).
  virtual Parts& parts() const = 0;
};

}  // namespace dgrl
