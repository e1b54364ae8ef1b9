#include "learning/goal_features.h"

#include <algorithm>

#include "core/error.h"
#include "learning/nets.h"

namespace dgrl {

GoalFeatures::GoalFeatures(const EnvSpec& spec, const LowLevelSettings& s,
                           GoalAutoencoder& autoencoder)
    : obs_mask(relative_obs_mask(spec, s.relative_goal)),
      ae(autoencoder),
      spec_(spec),
      vq_(s.vq),
      bottleneck_(s.bottleneck),
      relative_(s.relative_goal),
      train_(s.train_quantizer || s.bottleneck),
      feat_(s.bottleneck && !s.relative_goal ? s.vq.groups * s.vq.group_dim : spec.goal_dim) {
  spec_normalizers(spec, &goal_center, &goal_half, &obs_offset, &obs_scale);
}

torch::Tensor GoalFeatures::quantized(const torch::Tensor& gn) {
  return bottleneck_ ? ae.quantize(gn) : torch::Tensor();
}

torch::Tensor GoalFeatures::goal_part(const torch::Tensor& gn, const torch::Tensor& zq) {
  if (!relative_) return bottleneck_ ? zq : gn;
  torch::NoGradGuard no_grad;
  return (bottleneck_ ? ae.decoder->forward(zq) : gn) * goal_half + goal_center;
}

torch::Tensor GoalFeatures::raw_features(const float* goals, int n, const torch::Tensor& o_raw) {
  return features(
      norm_goal(torch::from_blob(const_cast<float*>(goals), {n, spec_.goal_dim}).clone()), o_raw);
}

torch::Tensor GoalFeatures::subgoal_features(const Subgoal& subgoal, const torch::Tensor& o_raw) {
  if (subgoal.is_code && bottleneck_) {
    auto idx =
        torch::tensor(std::vector<int64_t>(subgoal.code.begin(), subgoal.code.end())).view({1, -1});
    return seen_from(goal_part(torch::Tensor(), ae.vq->embed(idx)), o_raw);
  }
  return features(norm_goal(to_tensor(subgoal.goal.data(), 1, spec_.goal_dim)), o_raw);
}

void GoalFeatures::row_input(const double* obs, const Subgoal& subgoal, const std::string& who,
                             float* in) {
  const int od = spec_.obs_dim, gd = spec_.goal_dim, zdim = vq_.groups * vq_.group_dim;
  const float* off = obs_offset.data_ptr<float>();
  const float* sc = obs_scale.data_ptr<float>();
  const float* mask = obs_mask.data_ptr<float>();
  const float* gc = goal_center.data_ptr<float>();
  const float* gh = goal_half.data_ptr<float>();
  for (int i = 0; i < od; ++i) {
    float v = (static_cast<float>(obs[i]) - off[i]) / sc[i];
    in[i] = relative_ ? v * mask[i] : v;
  }
  float* f = in + od;
  // the goal part: z_q (a code's codewords, or a raw goal's straight-through quantization), the
  // normalized goal, or with relative_goal the target in world units
  std::vector<float> zq, gn(static_cast<size_t>(gd)), world;
  const bool code = subgoal.is_code && bottleneck_;
  if (!code)
    for (int k = 0; k < gd; ++k) gn[k] = (static_cast<float>(subgoal.goal[k]) - gc[k]) / gh[k];
  if (bottleneck_) {
    zq.resize(static_cast<size_t>(zdim));
    if (code) {
      const float* emb = ae.vq->embedding.data_ptr<float>();
      const int L = ae.vq->codes(), d = ae.vq->group_dim();
      if (static_cast<int>(subgoal.code.size()) != vq_.groups)
        throw Error(who + ": a code tuple of " + std::to_string(subgoal.code.size()) +
                    " codes for " + std::to_string(vq_.groups) + " groups");
      for (int g = 0; g < vq_.groups; ++g) {
        const int c = subgoal.code[g];
        if (c < 0 || c >= L)
          throw Error(who + ": code " + std::to_string(c) + " of group " + std::to_string(g) +
                      " is not in 0.." + std::to_string(L - 1));
        std::copy_n(emb + (static_cast<size_t>(g) * L + c) * d, d,
                    zq.data() + static_cast<size_t>(g) * d);
      }
    } else {
      std::vector<float> z;
      std::vector<int64_t> idx(static_cast<size_t>(vq_.groups));
      mlp_row(ae.encoder, gn.data(), &z);
      ae.vq->nearest_row(z.data(), idx.data(), zq.data());
    }
  }
  if (!relative_) {
    std::copy_n(bottleneck_ ? zq.data() : gn.data(), feat_, f);
  } else {
    if (bottleneck_) mlp_row(ae.decoder, zq.data(), &world);
    const float* w = bottleneck_ ? world.data() : gn.data();
    const int at = spec_.achieved_in_obs;
    for (int k = 0; k < gd; ++k) f[k] = (w[k] * gh[k] + gc[k]) - static_cast<float>(obs[at + k]);
  }
}

bool GoalFeatures::begin_pass(const torch::Tensor& gn, Rng& rng, Pass* out,
                              std::string* nonfinite) {
  out->train = train_;
  if (!train_) return true;
  if (!ae.forward(gn, rng, &out->ae)) {
    *nonfinite = "goal encoder output";
    return false;
  }
  out->loss = out->ae.loss;
  return true;
}

int GoalFeatures::restart_due(const Pass& p, long long updates, Rng& rng) {
  if (!p.train || vq_.restart_interval <= 0 || updates % vq_.restart_interval != 0) return 0;
  return ae.restart_dead(p.ae, rng);
}

GoalFeatures::BatchFeatures GoalFeatures::batch_features(const torch::Tensor& gn, const Pass& p,
                                                         const torch::Tensor& obs_raw,
                                                         const torch::Tensor& next_obs_raw) {
  BatchFeatures f;
  if (relative_) {
    // one target, decoded once, seen from both states; nothing here carries a gradient
    auto target = goal_part(gn, bottleneck_ ? p.ae.q.z_q.detach() : torch::Tensor());
    f.at = seen_from(target, obs_raw);
    f.next_d = seen_from(target, next_obs_raw);
  } else {
    if (bottleneck_)
      f.at = vq_.critic_grad ? p.ae.q.z_q : p.ae.q.z_q.detach();
    else
      f.at = gn;
    f.next_d = f.at.detach();
  }
  f.at_d = f.at.detach();
  return f;
}

}  // namespace dgrl
