#pragma once
// The actor-critic parts that TD3Agent, RISAgent (SAC and RIS) and HRAC's manager share, in
// one place so that a fix to one learner's bookkeeping reaches the others. Torch header:
// learning/*.cpp and tests only.
//   ActorCritic: an actor, twin critics, their target networks and optimizers.
//   guarded_step: one optimizer step that a non-finite loss or gradient skips.
//   ActorCriticAgent::Parts: what the two low-level learners hold beside their own networks:
//     the goal-feature pipeline over the agent's quantizer, an ActorCritic, the update counters,
//     and the update's and the archive's shared steps.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/rng.h"
#include "learning/actor_critic_agent.h"
#include "learning/adam.h"
#include "learning/goal_features.h"
#include "learning/nets.h"
#include "learning/settings.h"

namespace dgrl {

// The networks are built by the learner, member by member, because each learner draws them
// from torch's generator in its own order (a seed's networks must stay that seed's): TD3 and
// HRAC build actor, actor_t, then make_critics; SAC and RIS the actor, make_critics, and RIS its
// actor_t last. The member names are the ones save_actor_critic / load_actor_critic (nets.h)
// read and write.
struct ActorCritic {
  torch::nn::Sequential actor{nullptr};
  torch::nn::Sequential actor_t{nullptr};  // TD3, HRAC: the target policy; RIS: the prior's
  torch::nn::Sequential q1{nullptr}, q2{nullptr}, q1_t{nullptr}, q2_t{nullptr};
  std::unique_ptr<FusedAdam> actor_opt, critic_opt;

  // q1, q2, q1_t, q2_t in that order (in inputs -> 1), the targets equal to the networks
  void make_critics(int in, const std::vector<int>& hidden);
  // actor_opt over the actor, critic_opt over both critics
  void make_optimizers(double actor_lr, double critic_lr, double critic_weight_decay);

  // min(Q1, Q2) of the networks and of the targets at critic inputs `in`
  torch::Tensor min_q(const torch::Tensor& in);
  torch::Tensor min_q_target(const torch::Tensor& in);
  // The twin critics' regression onto the TD target y at inputs `in`: MSE, or with huber
  // SmoothL1 (beta 1, HRAC's controller, which bounds the gradient of large TD errors), summed
  // over both critics; q1 holds Q1(in) for the statistics. The two critics run side by side
  // with two compute threads (run_pair).
  struct Regression {
    torch::Tensor loss, q1;
    torch::Tensor l1, l2;  // each critic's share of loss
    bool split = false;    // no gradient reaches `in` or y: l1's and l2's graphs are disjoint
  };
  Regression regress(const torch::Tensor& in, const torch::Tensor& y, bool huber);
  // Polyak steps of the critics' targets, and of the actor's
  void soft_update_critics(double tau);
  void soft_update_actor(double tau);
};

// zero_grad, backward of loss, then the optimizer's step unless the loss or a gradient is not
// finite: then the gradients are dropped, *nonfinite is set to "WHAT loss" or "WHAT gradient"
// and false is returned, with the networks at their last finite values.
bool guarded_step(FusedAdam& opt, const torch::Tensor& loss, const std::string& what,
                  std::string* nonfinite);

// TD target r + gamma * next_value, clipped to [-1/(1-gamma), 0] under sparse rewards when
// ActorCriticSettings::clip_target asks for it
torch::Tensor td_target(const torch::Tensor& reward, const torch::Tensor& next_value,
                        const ActorCriticSettings& t, bool sparse_reward);

struct ActorCriticAgent::Parts {
  // Over the agent's quantizer (a TorchGoalQuantizer, which must outlive the learner): sets
  // torch's generator to the stream right after the quantizer's draws (continue_stream) and
  // builds the goal features; the learner builds `ac` after, so its networks are the ones a seed
  // has always drawn. Nothing after construction draws from torch's generator (noise comes from
  // dgrl::Rng), so a checkpoint need not save it.
  Parts(const EnvSpec& spec, const LowLevelSettings& settings, GoalQuantizer& quantizer);
  virtual ~Parts() = default;
  Parts(const Parts&) = delete;
  Parts& operator=(const Parts&) = delete;

  EnvSpec spec;
  LowLevelSettings s;
  int od, gd, ad;  // observation, goal and action sizes
  std::unique_ptr<GoalFeatures> goals;
  ActorCritic ac;
  bool actor_target = true;  // whether ac.actor_t is in use (SAC has none): archived only then
  long long updates = 0;
  double last_actor_loss = 0;  // of the last actor step (TD3 steps it every policy_delay)

  // A batch as the update's tensors: raw observations, their policy's view (view_obs),
  // actions, rewards and normalized goals.
  struct BatchTensors {
    torch::Tensor obs_raw, next_obs_raw, obs, next_obs, act, rew, gn;
  };
  // false with st->nonfinite set when an input is not finite: checked before anything (EMA
  // codebooks included) changes state
  bool tensors_of(const Batch& batch, BatchTensors* b, UpdateStats* st);
  // The critics' and the quantizer's step on critic_loss + the pass's loss, each guarded as
  // guarded_step; counts the update. false with st->nonfinite set when it was skipped.
  bool step_critic(const torch::Tensor& critic_loss, const GoalFeatures::Pass& p, UpdateStats* st);
  // the same for a twin-critic regression, its two backward passes side by side when r.split
  // (the same gradients as one backward of the sum)
  bool step_critic(const ActorCritic::Regression& r, const GoalFeatures::Pass& p, UpdateStats* st);
  // the actor's guarded step; keeps its loss as last_actor_loss
  bool step_actor(const torch::Tensor& actor_loss, UpdateStats* st);
  // The update's end: dead-code restarts when due, and the statistics every learner reports
  // (q1 at the batch's actions gives q_mean).
  void finish(const torch::Tensor& critic_loss, const torch::Tensor& q1,
              const GoalFeatures::Pass& p, Rng& rng, UpdateStats* st);
  // state values (n) to steps-to-go (value_to_steps, the discount low.actor_critic.gamma)
  void steps_of(const torch::Tensor& v, int n, float* out) const;

  // The learner's archive, in this order: the learner's tag (save_tag), the policy-only tag,
  // the relative_goal tag, the autoencoder, the actor-critic (save_actor_critic), in a full
  // archive the autoencoder's optimizer, the learner's own entries (save_own), the counters.
  // A policy-only archive holds what acting and the planner's distances need (see
  // LowLevelAgent::save_policy). load reads it back; its errors are libtorch's (read_archive
  // turns them into one line) or, for a tag of another learner, check_tag's dgrl::Error.
  void save(torch::serialize::OutputArchive& ar, bool policy_only) const;
  void load(torch::serialize::InputArchive& ar, const std::string& source);

 private:
  bool step_critic(const torch::Tensor& critic_loss, const ActorCritic::Regression* split,
                   const GoalFeatures::Pass& p, UpdateStats* st);

 protected:
  // What a learner adds to the archive: a tag written first and checked first on load (which
  // learner wrote it), and its own networks and optimizers after the shared ones.
  virtual void save_tag(torch::serialize::OutputArchive& /*ar*/) const {}
  virtual void check_tag(torch::serialize::InputArchive& /*ar*/, const std::string& /*source*/) {}
  virtual void save_own(torch::serialize::OutputArchive& /*ar*/, bool /*policy_only*/) const {}
  virtual void load_own(torch::serialize::InputArchive& /*ar*/, bool /*policy_only*/) {}
};

}  // namespace dgrl
