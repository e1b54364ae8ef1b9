#pragma once
// Torch building blocks. Included only by learning/*.cpp and the learning tests: everything else
// sees the torch-free facades (low_level.h).
#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

#include "core/goal_env.h"

namespace dgrl {

// Linear-ReLU stack; no activation after the last layer.
torch::nn::Sequential make_mlp(int in, const std::vector<int>& hidden, int out);

// One input row through a make_mlp network (Linear, ReLU, ..., Linear) as plain loops over its
// weights, into out (resized). For one row libtorch's per-op dispatch costs several times the
// arithmetic (agents_cost.md, 2026-12-17). Equals net->forward up to float rounding: each dot
// product is summed in eight interleaved partial sums, not in GEMM's order.
void mlp_row(torch::nn::Sequential& net, const float* in, std::vector<float>* out);

// Polyak update target <- (1 - tau) * target + tau * source, parameter by parameter, as plain
// loops over the float buffers (a torch op pair per parameter cost more than the arithmetic).
void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau);
// target <- source exactly
void hard_update(torch::nn::Module& target, const torch::nn::Module& source);

// Keeps a module's parameters out of autograd while it lives: a loss that only passes through
// the module (the actor's through the critic) then skips the module's weight gradients, which
// would be thrown away, without changing the gradients that flow through it.
class FrozenParams {
 public:
  explicit FrozenParams(torch::nn::Module& m);
  ~FrozenParams();
  FrozenParams(const FrozenParams&) = delete;
  FrozenParams& operator=(const FrozenParams&) = delete;

 private:
  std::vector<torch::Tensor> params_;
};

// rows x cols float tensor viewing (a copy of) host data
torch::Tensor to_tensor(const std::vector<float>& v, int rows, int cols);
torch::Tensor to_tensor(const double* v, int rows, int cols);

// The spec's input normalizations as 1 x dim tensors: goals map to (g - center) / half with the
// goal bounds' centre and half-width (at least 1e-6), observations to (o - offset) / scale.
void spec_normalizers(const EnvSpec& spec, torch::Tensor* goal_center, torch::Tensor* goal_half,
                      torch::Tensor* obs_offset, torch::Tensor* obs_scale);

// low.relative_goal's observation mask, 1 x obs_dim: 0 on the achieved goal's x, y (HRAC's
// no_xy: a further goal component, AntFall's torso z, is also body state and stays), else 1; all
// ones without relative_goal. Throws when the spec declares no achieved goal in its observation.
torch::Tensor relative_obs_mask(const EnvSpec& spec, bool relative_goal);

// true when every element of t is finite
bool all_finite(const torch::Tensor& t);

// A discrete learner's replayed actions (n x 1 floats holding indices) as n x 1 int64 indices;
// dgrl::Error naming `who` when one is outside [0, num_actions) (another env's replay)
torch::Tensor action_indices(const torch::Tensor& actions, int num_actions, const std::string& who);

// A module or an optimizer as a sub-archive under `key` of a learner's archive.
void save_module(torch::serialize::OutputArchive& ar, const std::string& key,
                 const torch::nn::Module& m);
void load_module(torch::serialize::InputArchive& ar, const std::string& key, torch::nn::Module& m);
// The learner archive's relative_goal tag: a flat relative policy has an absolute one's shapes.
// Archives from before the tag have none and pass (the checkpoint's config hash guards them).
void save_relative_tag(torch::serialize::OutputArchive& ar, bool relative_goal);
void check_relative_tag(torch::serialize::InputArchive& ar, bool relative_goal,
                        const std::string& source);
// A discrete-action learner's tag: `key` holds its action count. A missing tag is another
// learner's archive (`learner` names the one expected, e.g. "a DQN learner's (low.algo dqn)"),
// another count another env's; each is a one-line dgrl::Error naming source.
void check_actions_tag(torch::serialize::InputArchive& ar, const std::string& key,
                       const std::string& learner, int64_t actions, const std::string& source);
// The opening of a discrete-action learner's archive over a goal autoencoder (A2C's, DQN's):
// the action tag under `key`, the policy-only mark, the relative_goal tag. load_ checks them as
// check_actions_tag and check_relative_tag do and returns whether the archive is policy-only.
void save_discrete_head(torch::serialize::OutputArchive& ar, const std::string& key,
                        int64_t actions, bool policy_only, bool relative_goal);
bool load_discrete_head(torch::serialize::InputArchive& ar, const std::string& key,
                        const std::string& learner, int64_t actions, bool relative_goal,
                        const std::string& source);
template <typename Opt>
void save_opt(torch::serialize::OutputArchive& ar, const std::string& key, const Opt& o) {
  torch::serialize::OutputArchive sub;
  o.save(sub);
  ar.write(key, sub);
}
template <typename Opt>
void load_opt(torch::serialize::InputArchive& ar, const std::string& key, Opt& o) {
  torch::serialize::InputArchive sub;
  ar.read(key, sub);
  o.load(sub);
}

// A learner archive as the bytes a checkpoint stores, and back. read_archive hands `read` the
// archive made from `bytes`; libtorch's errors on the way (a key missing, a tensor of another
// shape: a checkpoint of another config) become one Error, "SOURCE: WHAT does not match this
// config (libtorch's first line)". Errors `read` throws itself pass as they are.
std::string archive_bytes(torch::serialize::OutputArchive& ar);
void read_archive(const std::string& bytes, const std::string& source, const std::string& what,
                  const std::function<void(torch::serialize::InputArchive&)>& read);

// An actor and twin critics with their targets and optimizers, as TD3's, RIS's and HRAC's
// learners all hold them (members actor, q1, q2, actor_t, q1_t, q2_t, actor_opt, critic_opt):
// the networks always, the targets and optimizers in a full archive only. A policy-only archive
// loads with the targets set to the networks and the optimizers left fresh: fit for evaluation.
// with_actor_target false: the learner has no actor_t in use (SAC), and it is neither written
// nor read.
template <typename Parts>
void save_actor_critic(torch::serialize::OutputArchive& ar, const Parts& m, bool policy_only,
                       bool with_actor_target = true) {
  save_module(ar, "actor", *m.actor);
  save_module(ar, "q1", *m.q1);
  save_module(ar, "q2", *m.q2);
  if (policy_only) return;
  if (with_actor_target) save_module(ar, "actor_t", *m.actor_t);
  save_module(ar, "q1_t", *m.q1_t);
  save_module(ar, "q2_t", *m.q2_t);
  save_opt(ar, "actor_opt", *m.actor_opt);
  save_opt(ar, "critic_opt", *m.critic_opt);
}
template <typename Parts>
void load_actor_critic(torch::serialize::InputArchive& ar, Parts& m, bool policy_only,
                       bool with_actor_target = true) {
  load_module(ar, "actor", *m.actor);
  load_module(ar, "q1", *m.q1);
  load_module(ar, "q2", *m.q2);
  if (policy_only) {
    if (with_actor_target) hard_update(*m.actor_t, *m.actor);
    hard_update(*m.q1_t, *m.q1);
    hard_update(*m.q2_t, *m.q2);
    return;
  }
  if (with_actor_target) load_module(ar, "actor_t", *m.actor_t);
  load_module(ar, "q1_t", *m.q1_t);
  load_module(ar, "q2_t", *m.q2_t);
  load_opt(ar, "actor_opt", *m.actor_opt);
  load_opt(ar, "critic_opt", *m.critic_opt);
}

}  // namespace dgrl
