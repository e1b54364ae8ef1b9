#include "learning/adam.h"

#include <cmath>
#include <cstring>
#include <string>

#include "learning/adam_kernel.h"

namespace dgrl {

FusedAdam::FusedAdam(std::vector<torch::Tensor> params, AdamSettings settings)
    : params_(std::move(params)),
      steps_(params_.size(), 0),
      s_(settings),
      kernel_(adam_kernel::best()) {
  for (const auto& p : params_) {
    TORCH_CHECK(p.scalar_type() == torch::kFloat32 && p.is_contiguous() && p.device().is_cpu(),
                "FusedAdam takes contiguous float32 CPU parameters");
    exp_avg_.push_back(torch::zeros_like(p));
    exp_avg_sq_.push_back(torch::zeros_like(p));
  }
}

void FusedAdam::zero_grad() {
  for (auto& p : params_) p.mutable_grad().reset();
}

bool FusedAdam::grads_finite() const {
  // Non-finite floats are exactly those with all exponent bits set; OR-ing the masked bits is a
  // reduction the compiler vectorises, where a floating sum would stay serial.
  constexpr uint32_t kExp = 0x7f800000u;
  for (const auto& p : params_) {
    const torch::Tensor& g = p.grad();
    if (!g.defined()) continue;
    const torch::Tensor gc = g.contiguous();
    const float* d = gc.data_ptr<float>();
    const int64_t n = gc.numel();
    uint32_t all_ones = 0;
    for (int64_t j = 0; j < n; ++j) {
      uint32_t bits;
      std::memcpy(&bits, d + j, sizeof bits);
      all_ones |= static_cast<uint32_t>((bits & kExp) == kExp);
    }
    if (all_ones) return false;
  }
  return true;
}

void FusedAdam::step() {
  adam_kernel::Step k{};
  k.b1 = static_cast<float>(s_.beta1);
  k.b2 = static_cast<float>(s_.beta2);
  k.omb1 = static_cast<float>(1.0 - s_.beta1);
  k.omb2 = static_cast<float>(1.0 - s_.beta2);
  k.wd = static_cast<float>(s_.weight_decay);
  k.eps = static_cast<float>(s_.eps);
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor& p = params_[i];
    if (!p.grad().defined()) continue;
    const torch::Tensor g = p.grad().contiguous();
    TORCH_CHECK(g.numel() == p.numel(), "FusedAdam: gradient and parameter sizes differ");
    const int64_t t = ++steps_[i];
    const double bc1 = 1.0 - std::pow(s_.beta1, static_cast<double>(t));
    const double bc2 = 1.0 - std::pow(s_.beta2, static_cast<double>(t));
    k.step_size = static_cast<float>(s_.lr / bc1);
    k.sqrt_bc2 = static_cast<float>(std::sqrt(bc2));
    kernel_(k, p.data_ptr<float>(), exp_avg_[i].data_ptr<float>(), exp_avg_sq_[i].data_ptr<float>(),
            g.data_ptr<float>(), p.numel());
    // the writes bypassed torch's in-place ops: tell autograd the parameter changed
    p.unsafeGetTensorImpl()->bump_version();
  }
}

void FusedAdam::save(torch::serialize::OutputArchive& ar) const {
  ar.write("fused_adam", torch::tensor(int64_t{1}));
  for (size_t i = 0; i < params_.size(); ++i) {
    const std::string k = std::to_string(i);
    ar.write("exp_avg." + k, exp_avg_[i]);
    ar.write("exp_avg_sq." + k, exp_avg_sq_[i]);
    ar.write("step." + k, torch::tensor(steps_[i]));
  }
}

void FusedAdam::load(torch::serialize::InputArchive& ar) {
  torch::NoGradGuard no_grad;
  torch::Tensor tag;
  if (ar.try_read("fused_adam", tag)) {
    for (size_t i = 0; i < params_.size(); ++i) {
      const std::string k = std::to_string(i);
      torch::Tensor m, v, t;
      ar.read("exp_avg." + k, m);
      ar.read("exp_avg_sq." + k, v);
      ar.read("step." + k, t);
      TORCH_CHECK(m.sizes() == params_[i].sizes() && v.sizes() == params_[i].sizes(),
                  "optimizer moment ", i, " has shape ", m.sizes(), ", the parameter ",
                  params_[i].sizes());
      exp_avg_[i].copy_(m);
      exp_avg_sq_[i].copy_(v);
      steps_[i] = t.item<int64_t>();
    }
    return;
  }
  // An archive of torch::optim::Adam: let torch read it onto the same parameters, then take its
  // per-parameter state (keyed by the parameter's TensorImpl address, as torch keys it).
  torch::optim::Adam old(params_, torch::optim::AdamOptions(s_.lr));
  old.load(ar);
  for (size_t i = 0; i < params_.size(); ++i) {
    auto it = old.state().find(c10::guts::to_string(params_[i].unsafeGetTensorImpl()));
    if (it == old.state().end()) {
      exp_avg_[i].zero_();
      exp_avg_sq_[i].zero_();
      steps_[i] = 0;
      continue;
    }
    const auto& st = static_cast<const torch::optim::AdamParamState&>(*it->second);
    TORCH_CHECK(st.exp_avg().sizes() == params_[i].sizes(), "optimizer moment ", i, " has shape ",
                st.exp_avg().sizes(), ", the parameter ", params_[i].sizes());
    exp_avg_[i].copy_(st.exp_avg());
    exp_avg_sq_[i].copy_(st.exp_avg_sq());
    steps_[i] = st.step();
  }
}

}  // namespace dgrl
