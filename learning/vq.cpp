#include "learning/vq.h"

#include <cmath>

#include "core/error.h"

namespace dgrl {

FactorizedVQImpl::FactorizedVQImpl(const VQSettings& s)
    : G_(s.groups),
      L_(s.codes),
      d_(s.group_dim),
      decay_(s.decay),
      eps_(s.epsilon),
      beta_(s.commitment),
      dead_threshold_(s.dead_threshold) {
  if (G_ <= 0 || L_ <= 0 || d_ <= 0) throw Error("vq: groups, codes and group_dim must be > 0");
  embedding = register_buffer("embedding", torch::randn({G_, L_, d_}));
  cluster_size = register_buffer("cluster_size", torch::zeros({G_, L_}));
  embed_avg = register_buffer("embed_avg", embedding.clone());
  initialized_ = register_buffer("initialized", torch::zeros({}, torch::kBool));
}

VQOutput FactorizedVQImpl::forward(const torch::Tensor& z, bool update) {
  const int64_t B = z.size(0);
  auto zg = z.view({B, G_, d_}).transpose(0, 1);  // G x B x d
  torch::Tensor idx, e;
  {
    torch::NoGradGuard no_grad;
    auto zd = zg.detach();
    // ||z||^2 - 2 z.e + ||e||^2, batched over groups: G x B x L
    auto dist = zd.pow(2).sum(-1, true) - 2 * torch::bmm(zd, embedding.transpose(1, 2)) +
                embedding.pow(2).sum(-1).unsqueeze(1);
    idx = dist.argmin(-1);  // G x B
    // the codewords as they were before this batch's EMA step (as in Sonnet): G x B x d
    e = torch::gather(embedding, 1, idx.unsqueeze(-1).expand({G_, B, d_})).clone();
  }
  auto commit = (zg - e).pow(2).sum(-1).mean(-1).sum() * (beta_ / G_);
  auto zq_g = zg + (e - zg).detach();
  VQOutput out;
  out.z_q = zq_g.transpose(0, 1).reshape({B, G_ * d_});
  out.loss = commit;
  out.indices = idx.transpose(0, 1).contiguous();  // B x G
  // e was cloned, so the EMA step after the lookup leaves this output as it is
  if (update) ema_update(z, out.indices);
  return out;
}

void FactorizedVQImpl::ema_update(const torch::Tensor& z, const torch::Tensor& indices) {
  torch::NoGradGuard no_grad;
  const int64_t B = z.size(0);
  auto zd = z.detach().view({B, G_, d_}).transpose(0, 1);                         // G x B x d
  auto onehot = torch::one_hot(indices.transpose(0, 1), L_).to(z.scalar_type());  // G x B x L
  auto counts = onehot.sum(1);                                                    // G x L
  auto sums = torch::bmm(onehot.transpose(1, 2), zd);                             // G x L x d
  cluster_size.mul_(decay_).add_(counts, 1 - decay_);
  embed_avg.mul_(decay_).add_(sums, 1 - decay_);
  auto n = cluster_size.sum(-1, true);  // G x 1
  auto smoothed = (cluster_size + eps_) / (n + L_ * eps_) * n;
  embedding.copy_(embed_avg / smoothed.unsqueeze(-1));
}

void FactorizedVQImpl::nearest_row(const float* z, int64_t* idx, float* zq) const {
  TORCH_CHECK(embedding.is_contiguous(), "FactorizedVQ: codebooks are not contiguous");
  const float* emb = embedding.data_ptr<float>();
  for (int g = 0; g < G_; ++g) {
    const float* zg = z + static_cast<size_t>(g) * d_;
    const float* eg = emb + static_cast<size_t>(g) * L_ * d_;
    float z2 = 0;
    for (int k = 0; k < d_; ++k) z2 += zg[k] * zg[k];
    int best = 0;
    float best_d = 0;
    for (int l = 0; l < L_; ++l) {
      const float* e = eg + static_cast<size_t>(l) * d_;
      float dot = 0, e2 = 0;
      for (int k = 0; k < d_; ++k) {
        dot += zg[k] * e[k];
        e2 += e[k] * e[k];
      }
      const float dist = (z2 - 2 * dot) + e2;  // forward's ||z||^2 - 2 z.e + ||e||^2
      if (l == 0 || dist < best_d) {           // the first of equal distances, as argmin
        best = l;
        best_d = dist;
      }
    }
    idx[g] = best;
    const float* e = eg + static_cast<size_t>(best) * d_;
    for (int k = 0; k < d_; ++k) zq[g * d_ + k] = zg[k] + (e[k] - zg[k]);
  }
}

torch::Tensor FactorizedVQImpl::embed(const torch::Tensor& indices) const {
  const int64_t B = indices.size(0);
  auto idx = indices.transpose(0, 1).contiguous();  // G x B
  auto e = torch::gather(embedding, 1, idx.unsqueeze(-1).expand({G_, B, d_}));
  return e.transpose(0, 1).reshape({B, G_ * d_});
}

void FactorizedVQImpl::init_from(const torch::Tensor& z, Rng& rng) {
  torch::NoGradGuard no_grad;
  const int64_t B = z.size(0);
  auto zg = z.detach().view({B, G_, d_});
  for (int g = 0; g < G_; ++g)
    for (int l = 0; l < L_; ++l) {
      int64_t r = static_cast<int64_t>(rng.index(B));
      embedding[g][l].copy_(zg[r][g]);
    }
  embed_avg.copy_(embedding);
  cluster_size.fill_(1.0);
  initialized_.fill_(true);
}

int FactorizedVQImpl::restart_dead(const torch::Tensor& z, Rng& rng) {
  torch::NoGradGuard no_grad;
  const int64_t B = z.size(0);
  auto zg = z.detach().view({B, G_, d_});
  auto cs = cluster_size.accessor<float, 2>();
  int restarted = 0;
  for (int g = 0; g < G_; ++g)
    for (int l = 0; l < L_; ++l) {
      if (cs[g][l] >= dead_threshold_) continue;
      int64_t r = static_cast<int64_t>(rng.index(B));
      embedding[g][l].copy_(zg[r][g]);
      // give it one sample's worth of mass so the next EMA step does not erase it
      cluster_size[g][l].fill_(1.0);
      embed_avg[g][l].copy_(embedding[g][l]);
      ++restarted;
    }
  return restarted;
}

std::vector<int> FactorizedVQImpl::used_codes() const {
  auto cs = cluster_size.accessor<float, 2>();
  std::vector<int> used(G_, 0);
  for (int g = 0; g < G_; ++g)
    for (int l = 0; l < L_; ++l) used[g] += cs[g][l] >= dead_threshold_;
  return used;
}

std::vector<double> FactorizedVQImpl::perplexity() const {
  auto cs = cluster_size.accessor<float, 2>();
  std::vector<double> out(G_, 0);
  for (int g = 0; g < G_; ++g) {
    double n = 0, h = 0;
    for (int l = 0; l < L_; ++l) n += cs[g][l];
    for (int l = 0; l < L_; ++l) {
      double p = n > 0 ? cs[g][l] / n : 0;
      if (p > 0) h -= p * std::log(p);
    }
    out[g] = std::exp(h);
  }
  return out;
}

}  // namespace dgrl
