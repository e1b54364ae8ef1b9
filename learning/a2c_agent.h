#pragma once
// A2CAgent (algo "a2c"): HRAC's own discrete low level (trzhang0116/HRAC discrete/agent.py
// train_low_level_a2c, model.py LowLevelPolicyNet), an on-policy advantage actor-critic trained
// once per episode on that episode alone. Two networks over cat(view_obs(o), goal features): a
// policy head -> num_actions logits and a value head -> V, built in that order, with one Adam
// over both (HRAC's optimizer_l at ctrl_lr: low.actor_critic.actor_lr). Per episode of T steps:
//   reward   r_t = 1 when the subgoal is reached at t + 1, else 0 (HRAC's
//            compute_goal_reaching_reward; the replay's sparse 0/-1 reward plus one)
//   return   R_t = r_t + gamma R_{t+1} inside each segment of low.a2c.horizon steps from the
//            episode's start (the manager's proposal intervals), without bootstrapping at a
//            segment's end (HRAC's compute_return with horizon k)
//   loss     mean_t[-(R_t - V_t) log pi(a_t)] (the advantage held fixed) + mean_t[(R_t - V_t)^2]
//            - low.a2c.entropy * mean_t[H(pi_t)]
// The goal features are the other learners' (learning/goal_features.h): z_q of the goal with
// the bottleneck (DGRL+HRAC), the normalized goal without; the policy sees them detached, as
// HRAC's forward detaches the goal. The quantizer trains on the episode's goals inside update().
// Training draws actions from pi (act_sample); HRAC evaluates by sampling too
// (train.eval_stochastic: true); act() is the most probable action. Pimpl: torch stays in the .cpp.
#include <memory>
#include <string>
#include <vector>

#include "learning/low_level.h"

namespace dgrl {

// Not final: the tests pair a learner with its quantizer in one object.
class A2CAgent : public LowLevelAgent {
 public:
  // Over the agent's quantizer, which must outlive it. Throws dgrl::Error for a continuous env
  // or one without a sparse reward.
  A2CAgent(const EnvSpec& spec, const LowLevelSettings& settings, GoalQuantizer& quantizer);
  ~A2CAgent() override;
  A2CAgent(const A2CAgent&) = delete;
  A2CAgent& operator=(const A2CAgent&) = delete;

  const LowLevelSettings& settings() const override;
  // the most probable action's index (the first of equal logits) in action[0]
  void act(const double* obs, const Subgoal& subgoal, double* action) const override;
  // an index drawn from pi(. | o, g) with one uniform draw of rng; always true
  bool act_sample(const double* obs, const Subgoal& subgoal, Rng& rng,
                  double* action) const override;
  void act_batch(const float* obs, const float* goals, int n, float* actions) const override;
  // A2C's V counts discounted arrivals inside a segment, which is not a distance: throws
  // dgrl::Error (settings.cpp refuses graph.edge_cost: critic with this learner)
  void distance_batch(const float* obs, const float* goals, int n, float* out) const override;
  // batch: the newest episode, whole and in order (ReplayBuffer::newest_episode). One Adam step.
  // critic_loss reports the value loss, actor_loss the policy loss, q_mean the mean of V.
  UpdateStats update(const Batch& batch, Rng& rng) override;
  bool on_policy() const override { return true; }
  long long updates() const override;

  std::string save() const override;
  std::string save_policy() const override;
  void load(const std::string& bytes, const std::string& source) override;

  // pi(. | o, g) of one observation and subgoal (num_actions probabilities), for tests and tools
  std::vector<double> probabilities(const double* obs, const Subgoal& subgoal) const;

 private:
  std::string archive(bool policy_only) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// HRAC's k-step returns: R_t = r_t + gamma R_{t+1} inside each segment [j h, (j + 1) h) of the
// T rewards, R at a segment's last step its reward (no bootstrapping)
std::vector<double> segment_returns(const std::vector<double>& rewards, double gamma, int horizon);

}  // namespace dgrl
