#include "learning/factor_autoencoder.h"

#include "core/error.h"
#include "core/rng.h"
#include "learning/adam.h"
#include "learning/nets.h"
#include "learning/vq.h"

namespace dgrl {

struct FactorAutoencoder::Impl {
  Impl(int input_dim, const FactorAutoencoderSettings& s, uint64_t seed)
      : s(s),
        input_dim(input_dim),
        latent(s.vq.groups * s.vq.group_dim),
        rng(seed),
        encoder(make_mlp(input_dim, s.vq.hidden, latent)),
        decoder(make_mlp(latent, s.vq.hidden, input_dim)),
        vq(s.vq),
        opt(params(), adam_settings(s.vq.lr)) {}

  std::vector<torch::Tensor> params() {
    auto p = encoder->parameters();
    for (auto& t : decoder->parameters()) p.push_back(t);
    return p;
  }
  torch::Tensor input(const float* x, int n) const {
    return torch::from_blob(const_cast<float*>(x), {n, input_dim}, torch::kFloat32).clone();
  }
  torch::Tensor decoded(const torch::Tensor& zq) { return torch::sigmoid(decoder->forward(zq)); }

  FactorAutoencoderSettings s;
  int input_dim, latent;
  Rng rng;
  torch::nn::Sequential encoder, decoder;
  FactorizedVQ vq;
  FusedAdam opt;
  long long updates = 0;
};

namespace {
// The weights are drawn from torch's global generator, so it is seeded first; the members after
// it (codebook initialization, restarts) draw from the demo's own Rng.
uint64_t seeded(uint64_t seed) {
  torch::manual_seed(seed);
  return seed;
}
}  // namespace

FactorAutoencoder::FactorAutoencoder(int input_dim, const FactorAutoencoderSettings& s,
                                     uint64_t seed) {
  if (input_dim <= 0) throw Error("factor autoencoder: input_dim must be > 0");
  if (s.batch_size <= 0) throw Error("factor autoencoder: batch_size must be > 0");
  m_ = std::make_unique<Impl>(input_dim, s, seeded(seed));
}

FactorAutoencoder::~FactorAutoencoder() = default;

FactorAutoencoder::Step FactorAutoencoder::train_step(const float* x, int n) {
  auto& m = *m_;
  auto xt = m.input(x, n);
  auto z = m.encoder->forward(xt);
  if (!m.vq->initialized()) m.vq->init_from(z.detach(), m.rng);
  auto q = m.vq->forward(z, false);  // the EMA step waits until the losses are known finite
  auto recon = torch::mse_loss(m.decoded(q.z_q), xt);
  auto loss = recon + q.loss;
  m.opt.zero_grad();
  loss.backward();
  if (!all_finite(loss) || !m.opt.grads_finite())
    throw Error("factor autoencoder: non-finite loss or gradient at update " +
                std::to_string(m.updates) + "; lower vq.lr");
  m.opt.step();
  m.vq->ema_update(z.detach(), q.indices);
  ++m.updates;
  Step st;
  st.recon = recon.item<double>();
  st.commit = q.loss.item<double>();
  if (m.s.vq.restart_interval > 0 && m.updates % m.s.vq.restart_interval == 0)
    st.restarted_codes = m.vq->restart_dead(z.detach(), m.rng);
  return st;
}

std::vector<int64_t> FactorAutoencoder::encode(const float* x, int n) const {
  torch::NoGradGuard no_grad;
  auto idx = m_->vq->forward(m_->encoder->forward(m_->input(x, n)), false).indices.contiguous();
  const int64_t* p = idx.data_ptr<int64_t>();
  return std::vector<int64_t>(p, p + static_cast<size_t>(n) * groups());
}

std::vector<float> FactorAutoencoder::decode(const std::vector<int64_t>& codes, int n) const {
  const int G = groups(), L = this->codes(), d = m_->s.vq.group_dim;
  if (codes.size() != static_cast<size_t>(n) * G)
    throw Error("factor autoencoder: decode needs n x groups codes");
  torch::NoGradGuard no_grad;
  auto zq = torch::zeros({n, G * d});
  auto emb = m_->vq->embedding.contiguous();
  const float* e = emb.data_ptr<float>();
  float* z = zq.data_ptr<float>();
  for (int i = 0; i < n; ++i)
    for (int g = 0; g < G; ++g) {
      const int64_t c = codes[static_cast<size_t>(i) * G + g];
      if (c < 0) continue;  // the zero vector
      if (c >= L) throw Error("factor autoencoder: code " + std::to_string(c) + " >= codes");
      std::copy_n(e + (static_cast<size_t>(g) * L + c) * d, d,
                  z + (static_cast<size_t>(i) * G + g) * d);
    }
  auto out = m_->decoded(zq).contiguous();
  const float* p = out.data_ptr<float>();
  return std::vector<float>(p, p + static_cast<size_t>(n) * m_->input_dim);
}

int FactorAutoencoder::groups() const { return m_->vq->groups(); }
int FactorAutoencoder::codes() const { return m_->vq->codes(); }
int FactorAutoencoder::input_dim() const { return m_->input_dim; }
std::vector<int> FactorAutoencoder::used_codes() const { return m_->vq->used_codes(); }
std::vector<double> FactorAutoencoder::perplexity() const { return m_->vq->perplexity(); }

}  // namespace dgrl
