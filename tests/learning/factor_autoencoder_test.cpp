// FactorAutoencoder: training through the code groups lowers the reconstruction error, a seed
// fixes the model, a code of -1 is the zero vector, and bad code tuples are errors.
#include "learning/factor_autoencoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/rng.h"

namespace dgrl {
namespace {

// Two independent factors, a in 0..5 and b in 0..5, as two one-hot blocks of 6: n x 12.
std::vector<float> two_factor_batch(Rng& rng, int n) {
  std::vector<float> x(static_cast<size_t>(n) * 12, 0.0f);
  for (int i = 0; i < n; ++i) {
    x[i * 12 + rng.index(6)] = 1;
    x[i * 12 + 6 + rng.index(6)] = 1;
  }
  return x;
}

FactorAutoencoderSettings small() {
  FactorAutoencoderSettings s;
  s.vq.codes = 16;
  s.vq.group_dim = 4;
  s.vq.hidden = {32};
  s.vq.lr = 3e-3;
  s.batch_size = 64;
  return s;
}

TEST(FactorAutoencoder, TrainingLowersTheReconstructionError) {
  FactorAutoencoder ae(12, small(), 1);
  Rng rng(2);
  double first = 0, last = 0;
  for (int step = 0; step < 600; ++step) {
    auto x = two_factor_batch(rng, 64);
    const auto st = ae.train_step(x.data(), 64);
    ASSERT_TRUE(std::isfinite(st.recon));
    if (step < 20) first += st.recon / 20;
    if (step >= 580) last += st.recon / 20;
  }
  EXPECT_LT(last, 0.5 * first) << "first " << first << " last " << last;
  EXPECT_EQ(ae.groups(), 2);
  EXPECT_EQ(ae.used_codes().size(), 2u);
  EXPECT_EQ(ae.perplexity().size(), 2u);
}

TEST(FactorAutoencoder, OneSeedOneModel) {
  auto train = [](uint64_t seed) {
    FactorAutoencoder ae(12, small(), seed);
    Rng rng(5);
    for (int step = 0; step < 50; ++step) {
      auto x = two_factor_batch(rng, 64);
      ae.train_step(x.data(), 64);
    }
    Rng probe(9);
    auto x = two_factor_batch(probe, 32);
    auto codes = ae.encode(x.data(), 32);
    auto out = ae.decode(codes, 32);
    return std::make_pair(codes, out);
  };
  const auto a = train(3), b = train(3), c = train(4);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.second, c.second);
}

TEST(FactorAutoencoder, MinusOneIsTheZeroVectorAndBadTuplesAreErrors) {
  FactorAutoencoder ae(12, small(), 0);
  Rng rng(1);
  auto x = two_factor_batch(rng, 64);
  ae.train_step(x.data(), 64);
  const auto codes = ae.encode(x.data(), 1);
  ASSERT_EQ(codes.size(), 2u);
  const auto full = ae.decode(codes, 1);
  const auto zeroed = ae.decode({codes[0], -1}, 1);
  const auto none = ae.decode({-1, -1}, 1);
  EXPECT_EQ(full.size(), 12u);
  EXPECT_NE(full, zeroed);
  EXPECT_NE(zeroed, none);
  EXPECT_THROW(ae.decode({0}, 1), Error);      // n x groups codes
  EXPECT_THROW(ae.decode({0, 16}, 1), Error);  // past the codebook
}

}  // namespace
}  // namespace dgrl
