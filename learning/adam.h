#pragma once
// Adam with torch.optim.Adam's update (bias corrections, L2 weight decay added to the gradient,
// eps outside the square root), applied in one pass per parameter over its float buffers.
// Included only by learning/*.cpp and the learning tests, like nets.h.
//
// Why not torch::optim::Adam: it issues about eight tensor ops per parameter and step, each with
// its dispatch and a temporary the size of the parameter. For dgrl's 300-wide MLPs trained on
// one thread that overhead was as large as the arithmetic (bench/results/agents_cost.md,
// 2026-12-17); one loop that reads the gradient and both moments once costs a fraction of it.
// The results equal torch's up to float rounding (tests/learning/adam_test.cpp).
#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace dgrl {

namespace adam_kernel {
struct Step;
}

struct AdamSettings {
  double lr = 1e-3;
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0.0;  // L2, added to the gradient as torch.optim.Adam does
};

inline AdamSettings adam_settings(double lr, double weight_decay = 0.0) {
  AdamSettings s;
  s.lr = lr;
  s.weight_decay = weight_decay;
  return s;
}

class FusedAdam {
 public:
  FusedAdam(std::vector<torch::Tensor> params, AdamSettings settings);

  // Drops the gradients: the next backward writes fresh ones instead of adding to zeros.
  void zero_grad();
  // Steps every parameter that has a gradient (one without is left alone, its moments and step
  // count too, as torch does).
  void step();
  // true when no gradient holds a NaN or Inf
  bool grads_finite() const;

  // The moments and step counts. load() also reads an archive written by torch::optim::Adam for
  // the same parameters, so that checkpoints made before this class resume with their moments.
  void save(torch::serialize::OutputArchive& ar) const;
  void load(torch::serialize::InputArchive& ar);

  const std::vector<torch::Tensor>& parameters() const { return params_; }
  const AdamSettings& settings() const { return s_; }

 private:
  std::vector<torch::Tensor> params_, exp_avg_, exp_avg_sq_;
  std::vector<int64_t> steps_;
  AdamSettings s_;
  // the arithmetic over one parameter (adam_kernel.h), the widest this CPU runs
  void (*kernel_)(const adam_kernel::Step&, float*, float*, float*, const float*, int64_t);
};

}  // namespace dgrl
