#pragma once
// DQNAgent (algo "dqn"): the low level of a discrete-action env (EnvSpec::num_actions > 0), a
// goal-conditioned (double) DQN over the replay's HER-relabelled transitions. One network
// Q(view_obs(o), goal features) -> num_actions values; acting is its argmax, written to
// action[0] as the action's index; training acts epsilon-greedily (act_sample). The goal
// features are the continuous learners' (learning/goal_features.h): z_q of the goal with the
// bottleneck, the normalized goal without, relative_goal as theirs; the agent's GoalQuantizer is
// trained inside update() as theirs is.
//
// Where it stands to HRAC's discrete low level (trzhang0116/HRAC discrete/agent.py and model.py,
// LowLevelPolicyNet): HRAC's controller is an on-policy A2C (policy and value heads over
// cat(state, goal), hidden 300, Adam 1e-4, entropy 0.01, k-step returns inside each manager
// interval), trained once per episode on that episode alone. The trainer here learns the low
// level off-policy from replay (LowLevelAgent::update on sampled batches), so this learner is the
// off-policy counterpart that the seed's appendix C.2 uses for its discrete tasks (goal-
// conditioned Q-learning with epsilon-greedy exploration), with HRAC's sizes and rates where
// the configs say so. Pimpl: the torch types stay in dqn_agent.cpp.
#include <memory>
#include <string>
#include <vector>

#include "learning/low_level.h"

namespace dgrl {

// Not final: the tests pair a learner with its quantizer in one object.
class DQNAgent : public LowLevelAgent {
 public:
  // Over the agent's quantizer, which must outlive it. Throws dgrl::Error for a continuous env.
  DQNAgent(const EnvSpec& spec, const LowLevelSettings& settings, GoalQuantizer& quantizer);
  ~DQNAgent() override;
  DQNAgent(const DQNAgent&) = delete;
  DQNAgent& operator=(const DQNAgent&) = delete;

  const LowLevelSettings& settings() const override;
  // the greedy action's index (the first of equal values) in action[0]
  void act(const double* obs, const Subgoal& subgoal, double* action) const override;
  // epsilon-greedy (low.dqn.epsilon) from rng; always true
  bool act_sample(const double* obs, const Subgoal& subgoal, Rng& rng,
                  double* action) const override;
  // greedy indices, one per row, as floats
  void act_batch(const float* obs, const float* goals, int n, float* actions) const override;
  // from V(o, g) = max_a Q(o, g, a) (value_to_steps)
  void distance_batch(const float* obs, const float* goals, int n, float* out) const override;
  // One TD step of Q toward r + gamma * Q_target(o', argmax_a Q(o', a)) (double_q) or
  // r + gamma * max_a Q_target(o', a), then a Polyak step of the target (tau).
  UpdateStats update(const Batch& batch, Rng& rng) override;
  long long updates() const override;

  std::string save() const override;
  std::string save_policy() const override;
  void load(const std::string& bytes, const std::string& source) override;

  // Q(o, g, .) of one observation and subgoal (num_actions values), for tests and tools
  std::vector<double> q_values(const double* obs, const Subgoal& subgoal) const;

 private:
  std::string archive(bool policy_only) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgrl
