#pragma once
// RISAgent: goal-conditioned soft actor-critic with a tanh-squashed Gaussian actor and twin
// critics, on z_q of the goal (bottleneck) or on the normalized goal.
//   algo "sac": SAC+HER with an automatic entropy temperature (target entropy -act_dim).
//   algo "ris": Reinforcement learning with Imagined Subgoals (Chane-Sane et al., ICML 2021): no
//     entropy bonus; the actor is pulled (weight RISSettings::alpha) towards a prior policy, the
//     target actor averaged over subgoals imagined by a high-level policy pi_H(s_g | s, g), which
//     is itself trained by advantage-weighted regression onto replay candidates.
// Deviation from RIS: RIS's subgoals are full states; ours are goal-space points (the goal_dim-d
// world positions the envs' goals are), so pi_H is a Laplace distribution over goal space. Where
// a subgoal must stand in for a state (the value V(subgoal, g)), the current observation with
// its achieved-goal entries obs[0:goal_dim] replaced by the subgoal is used.
// Pimpl: the torch types stay in ris_agent.cpp; what it shares with TD3Agent (goal features,
// actor-critic bookkeeping, archive) is ActorCriticAgent's (learning/actor_critic_agent.h).
#include <memory>
#include <string>

#include "learning/actor_critic_agent.h"

namespace dgrl {

// Extra quantities of the last update(), beyond UpdateStats.
struct RISStats {
  double alpha = 0;       // sac: the current entropy temperature; ris: RISSettings::alpha
  double log_prob = 0;    // mean log pi(a | s, g) of the actor's sampled actions (tanh-corrected)
  double kl = 0;          // ris: mean KL estimate log pi - log prior
  double high_loss = 0;   // ris: advantage-weighted negative log-likelihood of pi_H
  double adv_mean = 0;    // ris: mean advantage cost(mu) - cost(candidate) over the batch
  double rep_commit = 0;  // ris + bottleneck: commitment of candidate, goal and subgoal encodings
};

// Not final: the tests pair a learner with its quantizer in one object.
class RISAgent : public ActorCriticAgent {
 public:
  // Throws dgrl::Error unless settings.algo is "sac" or "ris" (or for "ris" when the
  // observation is shorter than the goal, see above).
  // Over the agent's quantizer, which must outlive it (ActorCriticAgent::Parts).
  RISAgent(const EnvSpec& spec, const LowLevelSettings& settings, GoalQuantizer& quantizer);
  ~RISAgent() override;

  void act(const double* obs, const Subgoal& subgoal, double* action) const override;
  // tanh of a sample from the actor's Gaussian (SAC's and RIS's exploration)
  bool act_sample(const double* obs, const Subgoal& subgoal, Rng& rng,
                  double* action) const override;
  void act_batch(const float* obs, const float* goals, int n, float* actions) const override;
  void distance_batch(const float* obs, const float* goals, int n, float* out) const override;
  // "ris" needs batch.cand_obs / cand_goal (n rows each); throws dgrl::Error without them.
  UpdateStats update(const Batch& batch, Rng& rng) override;
  bool wants_candidates() const override;

  // ris: the mean of pi_H(. | obs, goal) in world units (goal_dim); obs raw, goal in world units.
  // "sac" has no high-level policy and returns the goal itself.
  Vec predict_subgoal(const double* obs, const double* goal) const;
  const RISStats& last_stats() const;

 private:
  Parts& parts() const override;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgrl
