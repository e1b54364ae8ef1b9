#include "learning/nets.h"

#include <algorithm>
#include <cmath>

namespace dgrl {

torch::nn::Sequential make_mlp(int in, const std::vector<int>& hidden, int out) {
  torch::nn::Sequential seq;
  int prev = in;
  for (int h : hidden) {
    seq->push_back(torch::nn::Linear(prev, h));
    seq->push_back(torch::nn::ReLU());
    prev = h;
  }
  seq->push_back(torch::nn::Linear(prev, out));
  return seq;
}

void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  auto t = target.parameters();
  auto s = source.parameters();
  const float keep = static_cast<float>(1.0 - tau), take = static_cast<float>(tau);
  for (size_t i = 0; i < t.size(); ++i) {
    TORCH_CHECK(t[i].sizes() == s[i].sizes() && t[i].is_contiguous() && s[i].is_contiguous(),
                "soft_update: target and source parameters differ");
    float* __restrict dst = t[i].data_ptr<float>();
    const float* __restrict src = s[i].data_ptr<float>();
    for (int64_t j = 0, n = t[i].numel(); j < n; ++j) dst[j] = keep * dst[j] + take * src[j];
    t[i].unsafeGetTensorImpl()->bump_version();
  }
}

FrozenParams::FrozenParams(torch::nn::Module& m) {
  for (auto& p : m.parameters())
    if (p.requires_grad()) {
      p.requires_grad_(false);
      params_.push_back(p);
    }
}

FrozenParams::~FrozenParams() {
  for (auto& p : params_) p.requires_grad_(true);
}

void hard_update(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  auto t = target.parameters();
  auto s = source.parameters();
  for (size_t i = 0; i < t.size(); ++i) t[i].copy_(s[i]);
}

torch::Tensor to_tensor(const std::vector<float>& v, int rows, int cols) {
  return torch::from_blob(const_cast<float*>(v.data()), {rows, cols}, torch::kFloat32).clone();
}

torch::Tensor to_tensor(const double* v, int rows, int cols) {
  return torch::from_blob(const_cast<double*>(v), {rows, cols}, torch::kFloat64)
      .to(torch::kFloat32);
}

void spec_normalizers(const EnvSpec& spec, torch::Tensor* goal_center, torch::Tensor* goal_half,
                      torch::Tensor* obs_offset, torch::Tensor* obs_scale) {
  const int gd = spec.goal_dim;
  std::vector<double> c(gd), h(gd);
  for (int k = 0; k < gd; ++k) {
    c[k] = 0.5 * (spec.goal_low[k] + spec.goal_high[k]);
    h[k] = std::max(1e-6, 0.5 * (spec.goal_high[k] - spec.goal_low[k]));
  }
  *goal_center = to_tensor(c.data(), 1, gd);
  *goal_half = to_tensor(h.data(), 1, gd);
  if (obs_offset) *obs_offset = to_tensor(spec.obs_offset.data(), 1, spec.obs_dim);
  if (obs_scale) *obs_scale = to_tensor(spec.obs_scale.data(), 1, spec.obs_dim);
}

bool all_finite(const torch::Tensor& t) { return torch::isfinite(t).all().item<bool>(); }

void save_module(torch::serialize::OutputArchive& ar, const std::string& key,
                 const torch::nn::Module& m) {
  torch::serialize::OutputArchive sub;
  m.save(sub);
  ar.write(key, sub);
}

void load_module(torch::serialize::InputArchive& ar, const std::string& key, torch::nn::Module& m) {
  torch::serialize::InputArchive sub;
  ar.read(key, sub);
  m.load(sub);
}

}  // namespace dgrl
