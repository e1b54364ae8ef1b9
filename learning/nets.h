#pragma once
// Torch building blocks. Included only by learning/*.cpp and the learning tests: everything else
// sees the torch-free facades (low_level.h).
#include <torch/torch.h>

#include <string>
#include <vector>

#include "core/goal_env.h"

namespace dgrl {

// Linear-ReLU stack; no activation after the last layer.
torch::nn::Sequential make_mlp(int in, const std::vector<int>& hidden, int out);

// One input row through a make_mlp network (Linear, ReLU, ..., Linear) as plain loops over its
// weights, into out (resized). For one row libtorch's per-op dispatch costs several times the
// arithmetic (agents_cost.md, session 14). Equals net->forward up to float rounding: each dot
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

// A module or an optimizer as a sub-archive under `key` of a learner's archive.
void save_module(torch::serialize::OutputArchive& ar, const std::string& key,
                 const torch::nn::Module& m);
void load_module(torch::serialize::InputArchive& ar, const std::string& key, torch::nn::Module& m);
// The learner archive's relative_goal tag: a flat relative policy has an absolute one's shapes.
// Archives from before the tag have none and pass (the checkpoint's config hash guards them).
void save_relative_tag(torch::serialize::OutputArchive& ar, bool relative_goal);
void check_relative_tag(torch::serialize::InputArchive& ar, bool relative_goal,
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

}  // namespace dgrl
