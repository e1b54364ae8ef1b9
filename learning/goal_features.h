#pragma once
// GoalFeatures: how a goal-conditioned learner (TD3Agent, RISAgent) sees its inputs, in one
// place so that the two learners cannot drift apart. Torch header: learning/*.cpp and tests only.
//
//   observation o (raw)  -> view_obs: (o - offset) / scale, with relative_goal without the
//                           achieved goal's x, y (full_obs keeps them: RIS's pi_H needs them)
//   goal g (world units) -> norm_goal: gn = (g - center) / half, from the spec's goal bounds
//                        -> goal_part: what depends on the goal alone: z_q (the bottleneck), gn,
//                           or with relative_goal the target in world units (the decoded
//                           prototype of g's code with the bottleneck, else g itself)
//                        -> seen_from(o): the observation's share; relative_goal: minus o's
//                           achieved goal (HIRO's goal transition g' = s + g - s' when one target
//                           is seen from two states), else nothing
// The policy's and critics' input is cat(view_obs(o), seen_from(goal_part(g), o)), feature_dim
// goal entries wide. GoalFeatures also runs the update's share of the goal autoencoder (encoder,
// FactorizedVQ, decoder) whose codes are the goal graph's nodes: the agent's GoalQuantizer
// (learning/goal_quantizer.h), which it trains but does not own.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "core/code_tuple.h"
#include "core/goal_env.h"
#include "core/rng.h"
#include "learning/goal_autoencoder.h"
#include "learning/low_level.h"

namespace dgrl {

class GoalFeatures {
 public:
  // Over the autoencoder of the agent's quantizer, which must outlive it; draws nothing from
  // torch's generator. Throws dgrl::Error for relative_goal on a spec without the achieved goal
  // in its observation.
  GoalFeatures(const EnvSpec& spec, const LowLevelSettings& s, GoalAutoencoder& ae);

  // goal entries of the policy's input: G * group_dim (z_q) with the bottleneck and without
  // relative_goal, else goal_dim
  int feature_dim() const { return feat_; }

  torch::Tensor norm_goal(const torch::Tensor& g) const { return (g - goal_center) / goal_half; }
  torch::Tensor full_obs(const torch::Tensor& o) const { return (o - obs_offset) / obs_scale; }
  torch::Tensor view_obs(const torch::Tensor& o) const {
    return relative_ ? full_obs(o) * obs_mask : full_obs(o);
  }
  // the achieved goal inside raw observations (relative_goal)
  torch::Tensor achieved(const torch::Tensor& o_raw) const {
    return o_raw.narrow(1, spec_.achieved_in_obs, spec_.goal_dim);
  }

  // z_q of normalized goals (no EMA step); undefined without the bottleneck
  torch::Tensor quantized(const torch::Tensor& gn);
  // the goal's share of the input, from gn and (with the bottleneck) its z_q. The decoder that
  // gives relative_goal's prototype learns from the reconstruction loss only: no gradient here.
  torch::Tensor goal_part(const torch::Tensor& gn, const torch::Tensor& zq);
  torch::Tensor seen_from(const torch::Tensor& part, const torch::Tensor& o_raw) const {
    return relative_ ? part - achieved(o_raw) : part;
  }
  // the goal features of normalized goals gn for raw observations o_raw
  torch::Tensor features(const torch::Tensor& gn, const torch::Tensor& o_raw) {
    return seen_from(goal_part(gn, quantized(gn)), o_raw);
  }
  // the same for n raw goals in world units (n x goal_dim floats), as the torch-free entry
  // points (act_batch, distance_batch) get them
  torch::Tensor raw_features(const float* goals, int n, const torch::Tensor& o_raw);
  // one subgoal's features at raw observations o_raw (1 row): a code through its codewords, a
  // goal through its encoding
  torch::Tensor subgoal_features(const Subgoal& subgoal, const torch::Tensor& o_raw);
  // The policy's whole input row, view_obs(obs) then the subgoal's features, into `in`
  // (obs_dim + feature_dim floats), as plain loops over the networks' weights (mlp_row,
  // nearest_row): the one-row act of every env step, without torch's per-op dispatch. Equal to
  // the tensor path up to float rounding. `who` names the caller in the errors for a code tuple
  // that does not fit the codebooks.
  void row_input(const double* obs, const Subgoal& subgoal, const std::string& who, float* in);

  // One update's quantizer pass. The quantizer trains (LowLevelSettings::train_quantizer, or
  // always with the bottleneck) as an autoencoder on the batch's goals; its EMA codebook step
  // waits for step_quantizer, after the learner has checked every loss and gradient.
  struct Pass {
    bool train = false;
    GoalAutoencoder::Pass ae;
    torch::Tensor loss;  // the autoencoder's, plus whatever the learner adds (RIS's commitments)
  };
  // false, with *nonfinite set and nothing changed, when the encoder's output is not finite
  bool begin_pass(const torch::Tensor& gn, Rng& rng, Pass* out, std::string* nonfinite);
  void step_quantizer(const Pass& p) { ae.step(p.ae); }
  // dead-code restarts every restart_interval updates (the count after this update)
  int restart_due(const Pass& p, long long updates, Rng& rng);
  // The goal input of an update's batch: at obs (`at`, carrying the critic's gradient into z_q
  // with VQSettings::critic_grad), the same detached (`at_d`, for the actor), and at next_obs
  // (`next_d`, for the TD target). They differ with relative_goal, where one target is seen
  // from each state.
  struct BatchFeatures {
    torch::Tensor at, at_d, next_d;
  };
  BatchFeatures batch_features(const torch::Tensor& gn, const Pass& p, const torch::Tensor& obs_raw,
                               const torch::Tensor& next_obs_raw);

  torch::Tensor goal_center, goal_half;  // 1 x goal_dim
  torch::Tensor obs_offset, obs_scale;   // 1 x obs_dim
  torch::Tensor obs_mask;  // 1 x obs_dim: 0 on the achieved goal's x, y (relative_goal), else 1
  GoalAutoencoder& ae;     // the agent's quantizer's (TorchGoalQuantizer::autoencoder)

 private:
  EnvSpec spec_;
  VQSettings vq_;
  bool bottleneck_, relative_, train_;
  int feat_;
};

}  // namespace dgrl
