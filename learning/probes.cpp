#include "learning/probes.h"

#include "core/error.h"
#include "core/rng.h"
#include "learning/adam.h"
#include "learning/frame_codec.h"
#include "learning/nets.h"

namespace dgrl {
namespace {

// rows of x, standardized with the training rows' statistics
struct Standardized {
  torch::Tensor all;  // n x dim
};
Standardized standardize(const std::vector<float>& x, int dim, const std::vector<int>& train) {
  if (dim < 1 || x.size() % size_t(dim) != 0) throw Error("probe: x is not n x dim");
  if (train.empty()) throw Error("probe: no training rows");
  const int64_t n = int64_t(x.size() / dim);
  auto all = torch::from_blob(const_cast<float*>(x.data()), {n, dim}, torch::kFloat32).clone();
  auto tr = all.index_select(0, torch::tensor(std::vector<int64_t>(train.begin(), train.end())));
  // a feature constant over the training rows (a collapsed code group) is centred, not scaled:
  // dividing by its ~0 spread would blow up its test rows' differences,
  auto mean = tr.mean(0), sd = tr.std(0, false);
  // rows; and a code seen on a handful of training rows gives a tiny spread there, so values are
  // clipped to +-10 standard deviations, beyond which a probe would only extrapolate
  sd = torch::where(sd > 1e-6, sd, torch::ones_like(sd));
  return {((all - mean) / sd).clamp(-10, 10)};
}

torch::Tensor rows(const std::vector<int>& idx) {
  return torch::tensor(std::vector<int64_t>(idx.begin(), idx.end()), torch::kInt64);
}

std::vector<int> draw(const std::vector<int>& from, int n, Rng& rng) {
  std::vector<int> b(n);
  for (int& v : b) v = from[rng.index(from.size())];
  return b;
}

}  // namespace

double probe_accuracy(const std::vector<float>& x, int dim, const std::vector<int>& y, int classes,
                      const std::vector<int>& train, const std::vector<int>& test,
                      const ProbeSettings& s, uint64_t seed) {
  if (test.empty() || classes < 2) throw Error("probe_accuracy: no test rows or < 2 classes");
  torch::manual_seed(seed);
  Rng rng(derive_seed(seed, "probe batches"));
  auto X = standardize(x, dim, train).all;
  auto Y = torch::tensor(std::vector<int64_t>(y.begin(), y.end()), torch::kInt64);
  auto net = make_mlp(dim, {s.hidden}, classes);
  FusedAdam opt(net->parameters(), adam_settings(s.lr));
  for (int i = 0; i < s.steps; ++i) {
    auto b = rows(draw(train, s.batch, rng));
    auto loss = torch::nn::functional::cross_entropy(net->forward(X.index_select(0, b)),
                                                     Y.index_select(0, b));
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  torch::NoGradGuard ng;
  auto t = rows(test);
  return net->forward(X.index_select(0, t))
      .argmax(1)
      .eq(Y.index_select(0, t))
      .to(torch::kFloat64)
      .mean()
      .item<double>();
}

double probe_r2(const std::vector<float>& x, int dim, const std::vector<float>& y,
                const std::vector<int>& train, const std::vector<int>& test, const ProbeSettings& s,
                uint64_t seed) {
  if (test.size() < 2) throw Error("probe_r2: fewer than 2 test rows");
  torch::manual_seed(seed);
  Rng rng(derive_seed(seed, "probe batches"));
  auto X = standardize(x, dim, train).all;
  auto Y = torch::tensor(y, torch::kFloat32).reshape({-1, 1});
  auto net = make_mlp(dim, {s.hidden}, 1);
  FusedAdam opt(net->parameters(), adam_settings(s.lr));
  for (int i = 0; i < s.steps; ++i) {
    auto b = rows(draw(train, s.batch, rng));
    auto loss = torch::mse_loss(net->forward(X.index_select(0, b)), Y.index_select(0, b));
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  torch::NoGradGuard ng;
  auto t = rows(test);
  auto yt = Y.index_select(0, t).to(torch::kFloat64);
  auto pred = net->forward(X.index_select(0, t)).to(torch::kFloat64);
  const double sse = (pred - yt).pow(2).sum().item<double>();
  const double ss = (yt - yt.mean()).pow(2).sum().item<double>();
  return ss > 0 ? 1.0 - sse / ss : 0.0;
}

double probe_decoder_mse(const std::vector<float>& x, int dim, const uint8_t* target, int views,
                         int px, const std::vector<int>& train, const std::vector<int>& test,
                         const ProbeSettings& s, uint64_t seed) {
  if (test.empty()) throw Error("probe_decoder_mse: no test rows");
  if (px < 16 || px % 8 != 0) throw Error("probe_decoder_mse: px must be a multiple of 8, >= 16");
  torch::manual_seed(seed);
  Rng rng(derive_seed(seed, "probe batches"));
  auto X = standardize(x, dim, train).all;
  FrameDecoder dec(dim, 3 * views, px);
  FusedAdam opt(dec->parameters(), adam_settings(s.lr));
  const int batch = std::min(s.batch, 64);
  for (int i = 0; i < s.steps; ++i) {
    const auto b = draw(train, batch, rng);
    auto loss = torch::mse_loss(dec->forward(X.index_select(0, rows(b))),
                                frame_pixels(target, b, views, px));
    opt.zero_grad();
    loss.backward();
    opt.step();
  }
  torch::NoGradGuard ng;
  double sum = 0;
  for (size_t from = 0; from < test.size(); from += 256) {
    std::vector<int> part(test.begin() + from, test.begin() + std::min(test.size(), from + 256));
    sum += torch::mse_loss(dec->forward(X.index_select(0, rows(part))),
                           frame_pixels(target, part, views, px), torch::Reduction::Sum)
               .item<double>();
  }
  return sum / (double(test.size()) * 3 * views * px * px);
}

}  // namespace dgrl
