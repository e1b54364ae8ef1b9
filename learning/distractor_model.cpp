#include "learning/distractor_model.h"

#include "core/error.h"
#include "core/rng.h"
#include "learning/adam.h"
#include "learning/frame_codec.h"
#include "learning/nets.h"
#include "learning/vq.h"

namespace dgrl {

namespace nn = torch::nn;

namespace {

// The weights are drawn from torch's global generator, so it is seeded before any module.
uint64_t seeded(uint64_t seed) {
  torch::manual_seed(seed);
  return seed;
}

void check(bool ok, const std::string& what) {
  if (!ok) throw Error("distractor model: " + what);
}

}  // namespace

struct DistractorModel::Impl {
  Impl(int px, int views, const DistractorModelSettings& s, uint64_t seed)
      : s(s), px(px), views(views), rng(seeded(seed)) {
    const int ch = 3 * views;
    latent = s.dgrl ? s.vq.groups * s.vq.group_dim : s.latent;
    encoder = make_frame_encoder(ch, px, s.vib ? 2 * latent : latent);
    std::vector<torch::Tensor> params = encoder->parameters();
    if (s.objective == "autoencoder") {
      decoder = FrameDecoder(latent, ch, px);
      for (auto& p : decoder->parameters()) params.push_back(p);
    } else {
      head = make_mlp(2 * latent + s.max_k, {256, 256}, s.actions);
      for (auto& p : head->parameters()) params.push_back(p);
    }
    if (s.dgrl) vq = FactorizedVQ(s.vq);
    opt = std::make_unique<FusedAdam>(params, adam_settings(s.lr));
  }

  torch::Tensor pixels(const uint8_t* frames, const std::vector<int>& idx) const {
    return frame_pixels(frames, idx, views, px);
  }

  struct Latent {
    torch::Tensor z, commit, kl, indices;
    torch::Tensor pre;  // the bottleneck's input, detached (its EMA step's)
  };
  // z before the bottleneck at test time: the VIB's mean, or the encoder's output
  torch::Tensor pre_bottleneck(const torch::Tensor& x01) {
    auto h = encoder->forward(x01 - 0.5);
    return s.vib ? h.narrow(1, 0, latent) : h;
  }
  Latent encode(const torch::Tensor& x01, bool train) {
    Latent l;
    auto h = encoder->forward(x01 - 0.5);
    torch::Tensor z = h;
    l.kl = torch::zeros({});
    if (s.vib) {
      auto mu = h.narrow(1, 0, latent), logvar = h.narrow(1, latent, latent).clamp(-10, 10);
      l.kl = 0.5 * (mu.pow(2) + logvar.exp() - logvar - 1).sum(1).mean();
      z = train ? mu + (0.5 * logvar).exp() * torch::randn_like(mu) : mu;
    }
    l.commit = torch::zeros({});
    if (s.dgrl) {
      if (!vq->initialized()) vq->init_from(z.detach(), rng);
      auto q = vq->forward(z, false);  // the EMA step waits until the losses are known finite
      l.commit = q.loss;
      l.indices = q.indices;
      l.z = q.z_q;
      l.pre = z.detach();
    } else {
      l.z = z;
    }
    return l;
  }
  torch::Tensor decode(const torch::Tensor& z) { return decoder->forward(z); }

  DistractorModelSettings s;
  int px, views, latent = 0;
  Rng rng;
  nn::Sequential encoder{nullptr}, head{nullptr};
  FrameDecoder decoder{nullptr};
  FactorizedVQ vq{nullptr};
  std::unique_ptr<FusedAdam> opt;
  long long updates = 0;
};

DistractorModel::DistractorModel(int frame_px, int views, const DistractorModelSettings& s,
                                 uint64_t seed) {
  check(frame_px >= 16 && frame_px <= 256 && frame_px % 8 == 0,
        "frame_px must be a multiple of 8 in 16..256");
  check(views >= 1 && views <= 4, "views must be 1..4");
  check(s.objective == "autoencoder" || s.objective == "inverse",
        "objective '" + s.objective + "' is unknown (autoencoder | inverse)");
  check(s.latent >= 1 && s.max_k >= 1 && s.actions >= 2 && s.batch >= 2 && s.lr > 0 &&
            s.vib_beta >= 0,
        "latent, max_k, batch >= 1 (batch >= 2), actions >= 2, lr > 0 and vib_beta >= 0");
  check(!s.dgrl || (s.vq.groups >= 1 && s.vq.codes >= 2 && s.vq.group_dim >= 1),
        "vq groups >= 1, codes >= 2, group_dim >= 1");
  m_ = std::make_unique<Impl>(frame_px, views, s, seed);
}

DistractorModel::~DistractorModel() = default;

DistractorModel::Step DistractorModel::train_step(const uint8_t* frames,
                                                  const std::vector<int>& idx,
                                                  const std::vector<int>& later,
                                                  const std::vector<int>& k,
                                                  const std::vector<int>& actions) {
  auto& m = *m_;
  const bool inverse = m.s.objective == "inverse";
  check(!idx.empty(), "train_step: an empty batch");
  if (inverse)
    check(later.size() == idx.size() && k.size() == idx.size() && actions.size() == idx.size(),
          "train_step: the inverse model needs later, k and actions for every sample");
  m.encoder->train();
  Step st;
  torch::Tensor task, loss;
  torch::Tensor z_for_ema, idx_for_ema;
  auto x = m.pixels(frames, idx);
  if (!inverse) {
    auto l = m.encode(x, true);
    z_for_ema = l.pre;
    idx_for_ema = l.indices;
    task = torch::mse_loss(m.decode(l.z), x);
    loss = task + l.commit + m.s.vib_beta * l.kl;
    st.commit = l.commit.item<double>();
    st.kl = l.kl.item<double>();
  } else {
    // both ends of each pair through the encoder in one batch, so that the bottleneck's EMA
    // step sees them together
    auto both = torch::cat({x, m.pixels(frames, later)}, 0);
    auto l = m.encode(both, true);
    z_for_ema = l.pre;
    idx_for_ema = l.indices;
    const int64_t n = int64_t(idx.size());
    auto kt = torch::tensor(std::vector<int64_t>(k.begin(), k.end()), torch::kInt64);
    check((kt >= 1).all().item<bool>() && (kt <= m.s.max_k).all().item<bool>(),
          "train_step: k outside 1..max_k");
    auto onehot = torch::one_hot(kt - 1, m.s.max_k).to(torch::kFloat32);
    auto logits =
        m.head->forward(torch::cat({l.z.narrow(0, 0, n), l.z.narrow(0, n, n), onehot}, 1));
    auto at = torch::tensor(std::vector<int64_t>(actions.begin(), actions.end()), torch::kInt64);
    task = torch::nn::functional::cross_entropy(logits, at);
    loss = task + l.commit + m.s.vib_beta * l.kl;
    st.accuracy = logits.argmax(1).eq(at).to(torch::kFloat32).mean().item<double>();
    st.commit = l.commit.item<double>();
    st.kl = l.kl.item<double>();
  }
  m.opt->zero_grad();
  loss.backward();
  if (!all_finite(loss) || !m.opt->grads_finite())
    throw Error("distractor model: non-finite loss or gradient at update " +
                std::to_string(m.updates) + "; lower its lr");
  m.opt->step();
  if (m.s.dgrl) {
    m.vq->ema_update(z_for_ema, idx_for_ema);
    if (m.s.vq.restart_interval > 0 && (m.updates + 1) % m.s.vq.restart_interval == 0)
      m.vq->restart_dead(z_for_ema, m.rng);
  }
  ++m.updates;
  st.loss = loss.item<double>();
  st.task = task.item<double>();
  return st;
}

std::vector<float> DistractorModel::represent(const uint8_t* frames,
                                              const std::vector<int>& idx) const {
  auto& m = *m_;
  torch::NoGradGuard ng;
  m.encoder->eval();
  std::vector<float> out;
  out.reserve(idx.size() * m.latent);
  for (size_t from = 0; from < idx.size(); from += 256) {
    std::vector<int> part(idx.begin() + from, idx.begin() + std::min(idx.size(), from + 256));
    torch::Tensor z = m.pre_bottleneck(m.pixels(frames, part));
    // with the bottleneck: its codewords, no EMA step
    if (m.s.dgrl && m.vq->initialized()) z = m.vq->forward(z, false).z_q;
    z = z.contiguous();
    out.insert(out.end(), z.data_ptr<float>(), z.data_ptr<float>() + z.numel());
  }
  return out;
}

std::vector<int64_t> DistractorModel::codes(const uint8_t* frames,
                                            const std::vector<int>& idx) const {
  auto& m = *m_;
  check(m.s.dgrl, "codes: this model has no bottleneck (dgrl false)");
  check(m.vq->initialized(), "codes: the model is not trained yet");
  torch::NoGradGuard ng;
  m.encoder->eval();
  std::vector<int64_t> out;
  for (size_t from = 0; from < idx.size(); from += 256) {
    std::vector<int> part(idx.begin() + from, idx.begin() + std::min(idx.size(), from + 256));
    auto ind = m.vq->forward(m.pre_bottleneck(m.pixels(frames, part)), false).indices.contiguous();
    out.insert(out.end(), ind.data_ptr<int64_t>(), ind.data_ptr<int64_t>() + ind.numel());
  }
  return out;
}

std::vector<uint8_t> DistractorModel::decode_codes(const std::vector<int64_t>& codes, int n) const {
  auto& m = *m_;
  check(m.s.dgrl && m.s.objective == "autoencoder",
        "decode_codes: only the autoencoder with the bottleneck decodes codes");
  const int G = m.s.vq.groups;
  check(n >= 1 && codes.size() == size_t(n) * G, "decode_codes: codes must be n x groups");
  for (int64_t c : codes) check(c >= 0 && c < m.s.vq.codes, "decode_codes: a code out of range");
  torch::NoGradGuard ng;
  auto ind = torch::tensor(codes, torch::kInt64).reshape({n, G});
  auto img = m.decode(m.vq->embed(ind));  // B x (V 3) x P x P in [0, 1]
  auto bytes = img.reshape({n, m.views, 3, m.px, m.px})
                   .permute({0, 1, 3, 4, 2})
                   .mul(255.0)
                   .round()
                   .clamp(0, 255)
                   .to(torch::kUInt8)
                   .contiguous();
  return std::vector<uint8_t>(bytes.data_ptr<uint8_t>(), bytes.data_ptr<uint8_t>() + bytes.numel());
}

int DistractorModel::latent_dim() const { return m_->latent; }
int DistractorModel::groups() const { return m_->s.dgrl ? m_->s.vq.groups : 0; }
std::vector<double> DistractorModel::perplexity() const {
  return m_->s.dgrl ? m_->vq->perplexity() : std::vector<double>{};
}
const DistractorModelSettings& DistractorModel::settings() const { return m_->s; }

}  // namespace dgrl
