#include "learning/goal_autoencoder.h"

#include <algorithm>
#include <mutex>

#include "core/error.h"
#include "learning/nets.h"

namespace dgrl {

GoalAutoencoder::GoalAutoencoder(int goal_dim, const VQSettings& s) {
  const int zdim = s.groups * s.group_dim;
  encoder = make_mlp(goal_dim, s.hidden, zdim);
  decoder = make_mlp(zdim, s.hidden, goal_dim);
  vq = FactorizedVQ(s);
  std::vector<torch::Tensor> params = encoder->parameters();
  for (auto& p : decoder->parameters()) params.push_back(p);
  opt = std::make_unique<FusedAdam>(params, adam_settings(s.lr));
}

bool GoalAutoencoder::forward(const torch::Tensor& gn, Rng& rng, Pass* out) {
  out->z = encoder->forward(gn);
  if (!all_finite(out->z)) return false;
  if (!vq->initialized()) vq->init_from(out->z, rng);
  out->q = vq->forward(out->z, false);
  out->recon = torch::mse_loss(decoder->forward(out->q.z_q), gn);
  out->loss = out->recon + out->q.loss;
  return true;
}

void GoalAutoencoder::step(const Pass& p) {
  vq->ema_update(p.z, p.q.indices);
  opt->step();
}

torch::Tensor GoalAutoencoder::quantize(const torch::Tensor& gn) {
  return vq->forward(encoder->forward(gn), false).z_q;
}

VQStats GoalAutoencoder::stats() const {
  VQStats s;
  s.used_codes = vq->used_codes();
  s.perplexity = vq->perplexity();
  return s;
}

void GoalAutoencoder::encode(const torch::Tensor& center, const torch::Tensor& half,
                             const double* goals, int n, std::vector<CodeTuple>* out) {
  torch::NoGradGuard no_grad;
  const int gd = static_cast<int>(center.size(1));
  const int G = vq->groups();
  out->resize(n);
  if (n == 1) {
    // the planner's every-step lookup of the agent's achieved goal: loops, not ~30 torch ops
    const float* c = center.data_ptr<float>();
    const float* h = half.data_ptr<float>();
    std::vector<float> g(static_cast<size_t>(gd)), z, zq(static_cast<size_t>(G) * vq->group_dim());
    for (int k = 0; k < gd; ++k) g[k] = (static_cast<float>(goals[k]) - c[k]) / h[k];
    mlp_row(encoder, g.data(), &z);
    std::vector<int64_t> idx(static_cast<size_t>(G));
    vq->nearest_row(z.data(), idx.data(), zq.data());
    CodeTuple& code = (*out)[0];
    code.resize(G);
    for (int k = 0; k < G; ++k) code[k] = static_cast<int32_t>(idx[k]);
    return;
  }
  const int chunk = 4096;
  for (int start = 0; start < n; start += chunk) {
    const int b = std::min(chunk, n - start);
    auto g = (to_tensor(goals + static_cast<size_t>(start) * gd, b, gd) - center) / half;
    auto idx = vq->forward(encoder->forward(g), false).indices.contiguous();
    const int64_t* p = idx.data_ptr<int64_t>();
    for (int i = 0; i < b; ++i) {
      CodeTuple& c = (*out)[start + i];
      c.resize(G);
      for (int k = 0; k < G; ++k) c[k] = static_cast<int32_t>(p[i * G + k]);
    }
  }
}

std::vector<double> GoalAutoencoder::decode(const torch::Tensor& center, const torch::Tensor& half,
                                            const CodeTuple& code) {
  torch::NoGradGuard no_grad;
  auto idx = torch::tensor(std::vector<int64_t>(code.begin(), code.end())).view({1, -1});
  auto g = (decoder->forward(vq->embed(idx)) * half + center).contiguous();
  const float* p = g.data_ptr<float>();
  return std::vector<double>(p, p + g.numel());
}

void GoalAutoencoder::save(torch::serialize::OutputArchive& ar) const {
  save_module(ar, "encoder", *encoder);
  save_module(ar, "decoder", *decoder);
  save_module(ar, "vq", *vq);
}

void GoalAutoencoder::load(torch::serialize::InputArchive& ar) {
  load_module(ar, "encoder", *encoder);
  load_module(ar, "decoder", *decoder);
  load_module(ar, "vq", *vq);
}

TorchGoalQuantizer::TorchGoalQuantizer(const EnvSpec& spec, const VQSettings& settings,
                                       uint64_t seed)
    : s_(settings), gd_(spec.goal_dim) {
  torch::Tensor obs_offset, obs_scale;
  spec_normalizers(spec, &center_, &half_, &obs_offset, &obs_scale);
  torch::manual_seed(derive_seed(seed, "networks"));
  ae_ = std::make_unique<GoalAutoencoder>(gd_, s_);
  at::Generator gen = at::globalContext().defaultGenerator(at::kCPU);
  std::lock_guard<std::mutex> lock(gen.mutex());
  stream_ = gen.get_state();
}

void TorchGoalQuantizer::continue_stream() const {
  at::Generator gen = at::globalContext().defaultGenerator(at::kCPU);
  std::lock_guard<std::mutex> lock(gen.mutex());
  gen.set_state(stream_);
}

void TorchGoalQuantizer::encode_batch(const double* goals, int n,
                                      std::vector<CodeTuple>* out) const {
  ae_->encode(center_, half_, goals, n, out);
}

torch::Tensor TorchGoalQuantizer::indices(const std::vector<CodeTuple>& codes) const {
  std::vector<int64_t> idx;
  idx.reserve(codes.size() * static_cast<size_t>(s_.groups));
  for (const CodeTuple& c : codes) {
    if (static_cast<int>(c.size()) != s_.groups)
      throw Error("goal quantizer: code " + to_string(c) + " has " + std::to_string(c.size()) +
                  " codes; the quantizer has " + std::to_string(s_.groups) + " groups");
    for (int32_t k : c) {
      if (k < 0 || k >= s_.codes)
        throw Error("goal quantizer: code " + to_string(c) + ": " + std::to_string(k) +
                    " is not in 0.." + std::to_string(s_.codes - 1));
      idx.push_back(k);
    }
  }
  return torch::tensor(idx, torch::kLong).view({static_cast<int64_t>(codes.size()), s_.groups});
}

Vec TorchGoalQuantizer::decode(const CodeTuple& code) const {
  indices({code});  // the check; decode itself is the single-row path the planner has used
  return ae_->decode(center_, half_, code);
}

std::vector<double> TorchGoalQuantizer::prototypes(const std::vector<CodeTuple>& codes) const {
  if (codes.empty()) return {};
  torch::NoGradGuard no_grad;
  auto g = (ae_->decoder->forward(ae_->vq->embed(indices(codes))) * half_ + center_).contiguous();
  const float* p = g.data_ptr<float>();
  return std::vector<double>(p, p + g.numel());
}

TorchGoalQuantizer& torch_quantizer(GoalQuantizer& q, const std::string& who) {
  auto* t = dynamic_cast<TorchGoalQuantizer*>(&q);
  if (!t)
    throw Error(who +
                ": the goal quantizer is not a TorchGoalQuantizer, so this learner cannot train "
                "it (build it with make_goal_quantizer)");
  return *t;
}

}  // namespace dgrl
