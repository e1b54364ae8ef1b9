// FactorizedVQ: the EMA step against a hand-computed case, straight-through gradients, grouping,
// usage statistics and dead-code restarts.
#include "learning/vq.h"

#include <gtest/gtest.h>

#include "learning/nets.h"

namespace dgrl {
namespace {

VQSettings one_group(int L, int d, double decay) {
  VQSettings s;
  s.groups = 1;
  s.codes = L;
  s.group_dim = d;
  s.decay = decay;
  s.epsilon = 0.0;
  s.commitment = 0.25;
  return s;
}

TEST(FactorizedVQ, EmaStepMatchesHandComputedCase) {
  // codes e = {0, 10}, counts N = {1, 1}, sums m = {0, 10}; batch z = {1, 2, 9}; decay 0.5.
  // assignments 1,2 -> code 0 and 9 -> code 1: counts {2, 1}, sums {3, 9}
  // N = 0.5 * {1,1} + 0.5 * {2,1} = {1.5, 1};  m = 0.5 * {0,10} + 0.5 * {3,9} = {1.5, 9.5}
  // e = m / N = {1, 9.5} (eps = 0: the smoothing is the identity)
  // commitment = 0.25 * mean((1-0)^2, (2-0)^2, (9-10)^2) = 0.25 * 2 = 0.5 (old codewords)
  FactorizedVQ vq(one_group(2, 1, 0.5));
  vq->embedding.copy_(torch::tensor({0.0f, 10.0f}).view({1, 2, 1}));
  vq->cluster_size.fill_(1.0);
  vq->embed_avg.copy_(vq->embedding);
  auto z = torch::tensor({1.0f, 2.0f, 9.0f}).view({3, 1});
  VQOutput out = vq->forward(z, true);
  EXPECT_EQ(out.indices[0][0].item<int64_t>(), 0);
  EXPECT_EQ(out.indices[1][0].item<int64_t>(), 0);
  EXPECT_EQ(out.indices[2][0].item<int64_t>(), 1);
  EXPECT_NEAR(vq->cluster_size[0][0].item<float>(), 1.5, 1e-6);
  EXPECT_NEAR(vq->cluster_size[0][1].item<float>(), 1.0, 1e-6);
  EXPECT_NEAR(vq->embed_avg[0][0][0].item<float>(), 1.5, 1e-6);
  EXPECT_NEAR(vq->embed_avg[0][1][0].item<float>(), 9.5, 1e-6);
  EXPECT_NEAR(vq->embedding[0][0][0].item<float>(), 1.0, 1e-6);
  EXPECT_NEAR(vq->embedding[0][1][0].item<float>(), 9.5, 1e-6);
  EXPECT_NEAR(out.loss.item<float>(), 0.5, 1e-6);
  // the output is the pre-update codeword of each row
  EXPECT_NEAR(out.z_q[0][0].item<float>(), 0.0, 1e-6);
  EXPECT_NEAR(out.z_q[2][0].item<float>(), 10.0, 1e-6);
}

TEST(FactorizedVQ, LaplaceSmoothingKeepsUnusedCodesFinite) {
  VQSettings s = one_group(3, 1, 0.9);
  s.epsilon = 1e-5;
  FactorizedVQ vq(s);
  vq->embedding.copy_(torch::tensor({0.0f, 5.0f, 100.0f}).view({1, 3, 1}));
  vq->cluster_size.zero_();
  vq->embed_avg.zero_();
  for (int i = 0; i < 50; ++i) vq->forward(torch::tensor({0.5f, 4.5f}).view({2, 1}), true);
  EXPECT_TRUE(torch::isfinite(vq->embedding).all().item<bool>());
  EXPECT_NEAR(vq->embedding[0][0][0].item<float>(), 0.5, 1e-3);
  EXPECT_NEAR(vq->embedding[0][1][0].item<float>(), 4.5, 1e-3);
}

TEST(FactorizedVQ, StraightThroughGradientIsIdentity) {
  torch::manual_seed(3);  // the same inputs every run
  FactorizedVQ vq(one_group(4, 2, 0.99));
  auto z = torch::randn({5, 2}, torch::requires_grad());
  VQOutput out = vq->forward(z, false);
  auto w = torch::randn({5, 2});
  (out.z_q * w).sum().backward();
  EXPECT_TRUE(torch::allclose(z.grad(), w));
  // and the forward value is the codeword itself, up to the rounding of z + (q - z): an absolute
  // error of a few float ulps of |z| (the default atol, 1e-8, fails near a zero codeword entry)
  EXPECT_TRUE(torch::allclose(out.z_q, vq->embed(out.indices), 1e-5, 1e-6));
}

TEST(FactorizedVQ, CommitmentGradientPullsTowardsCodeword) {
  FactorizedVQ vq(one_group(1, 1, 0.99));
  vq->embedding.fill_(2.0);
  auto z = torch::tensor({1.0f}).view({1, 1}).requires_grad_(true);
  vq->forward(z, false).loss.backward();
  // d/dz 0.25 * (z - 2)^2 = 0.5 * (z - 2) = -0.5
  EXPECT_NEAR(z.grad()[0][0].item<float>(), -0.5, 1e-6);
}

TEST(FactorizedVQ, GroupsQuantizeTheirOwnSegment) {
  VQSettings s;
  s.groups = 2;
  s.codes = 2;
  s.group_dim = 1;
  FactorizedVQ vq(s);
  // group 0 codes {0, 1}; group 1 codes {-5, 5}
  vq->embedding.copy_(torch::tensor({0.0f, 1.0f, -5.0f, 5.0f}).view({2, 2, 1}));
  auto z = torch::tensor({0.9f, -4.0f, 0.1f, 6.0f}).view({2, 2});
  VQOutput out = vq->forward(z, false);
  EXPECT_EQ(out.indices[0][0].item<int64_t>(), 1);
  EXPECT_EQ(out.indices[0][1].item<int64_t>(), 0);
  EXPECT_EQ(out.indices[1][0].item<int64_t>(), 0);
  EXPECT_EQ(out.indices[1][1].item<int64_t>(), 1);
  EXPECT_TRUE(torch::allclose(out.z_q, torch::tensor({1.0f, -5.0f, 0.0f, 5.0f}).view({2, 2})));
}

// nearest_row (one row, plain loops) picks forward's codes and gives its straight-through z_q
TEST(FactorizedVQ, OneRowLookupMatchesTheBatchedOne) {
  VQSettings s;
  s.groups = 3;
  s.codes = 16;
  s.group_dim = 4;
  FactorizedVQ vq(s);
  torch::manual_seed(5);
  Rng rng(2);
  vq->init_from(torch::randn({64, 12}), rng);
  auto z = torch::randn({500, 12});
  VQOutput q = vq->forward(z, false);
  int same = 0;
  for (int b = 0; b < 500; ++b) {
    auto row = z[b].contiguous();
    int64_t idx[3];
    float zq[12];
    vq->nearest_row(row.data_ptr<float>(), idx, zq);
    bool all = true;
    for (int g = 0; g < 3; ++g) all = all && idx[g] == q.indices[b][g].item<int64_t>();
    same += all;
    if (all) {
      for (int k = 0; k < 12; ++k) EXPECT_EQ(zq[k], q.z_q[b][k].item<float>()) << b << " " << k;
    }
  }
  // random rows are not near-ties: every one gets forward's codes
  EXPECT_EQ(same, 500);
}

TEST(FactorizedVQ, DeadCodesAreRestartedAndUsageCounted) {
  VQSettings s = one_group(4, 1, 0.5);
  s.dead_threshold = 0.1;
  FactorizedVQ vq(s);
  vq->embedding.copy_(torch::tensor({0.0f, 100.0f, 200.0f, 300.0f}).view({1, 4, 1}));
  vq->cluster_size.fill_(1.0);
  vq->embed_avg.copy_(vq->embedding);
  auto z = torch::tensor({0.1f, -0.1f, 0.2f}).view({3, 1});
  for (int i = 0; i < 10; ++i) vq->forward(z, true);  // codes 1..3 decay to ~0.001
  EXPECT_EQ(vq->used_codes()[0], 1);
  EXPECT_NEAR(vq->perplexity()[0], 1.0, 0.05);
  Rng rng(3);
  EXPECT_EQ(vq->restart_dead(z, rng), 3);
  EXPECT_EQ(vq->used_codes()[0], 4);
  // restarted codes sit on data points
  for (int l = 1; l < 4; ++l) EXPECT_LT(std::abs(vq->embedding[0][l][0].item<float>()), 0.25);
}

}  // namespace
}  // namespace dgrl
