// GoalAutoencoder: seeded construction, one training pass and step, a non-finite batch that
// changes nothing, the code tuples of goals in world units, and the archive round trip.
#include "learning/goal_autoencoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

namespace dgrl {
namespace {

VQSettings small() {
  VQSettings s;
  s.groups = 2;
  s.codes = 8;
  s.group_dim = 3;
  s.hidden = {16};
  return s;
}

torch::Tensor goals(int n) {
  // normalized goals spread over [-1, 1]^2
  auto t = torch::linspace(-1.0, 1.0, n);
  return torch::stack({t, t.flip(0) * 0.5}, 1).contiguous();
}

TEST(GoalAutoencoder, SameSeedSameNetworks) {
  torch::manual_seed(7);
  GoalAutoencoder a(2, small());
  torch::manual_seed(7);
  GoalAutoencoder b(2, small());
  auto gn = goals(5);
  EXPECT_TRUE(torch::equal(a.encoder->forward(gn), b.encoder->forward(gn)));
  EXPECT_TRUE(torch::equal(a.vq->embedding, b.vq->embedding));
}

TEST(GoalAutoencoder, PassThenStepTrainsEncoderAndCodebooks) {
  torch::manual_seed(1);
  GoalAutoencoder ae(2, small());
  Rng rng(3);
  auto gn = goals(32);
  GoalAutoencoder::Pass p;
  ASSERT_TRUE(ae.forward(gn, rng, &p));
  EXPECT_TRUE(ae.vq->initialized());  // the first batch filled the codebooks
  EXPECT_NEAR(p.loss.item<double>(), p.recon.item<double>() + p.q.loss.item<double>(), 1e-6);
  EXPECT_EQ(p.q.indices.sizes(), (std::vector<int64_t>{32, 2}));

  auto w_before = ae.encoder->parameters()[0].clone();
  auto counts_before = ae.vq->cluster_size.clone();
  ae.opt->zero_grad();
  p.loss.backward();
  ae.step(p);
  EXPECT_FALSE(torch::equal(w_before, ae.encoder->parameters()[0]));
  EXPECT_FALSE(torch::equal(counts_before, ae.vq->cluster_size));
}

TEST(GoalAutoencoder, NonFiniteGoalChangesNothing) {
  torch::manual_seed(1);
  GoalAutoencoder ae(2, small());
  Rng rng(3);
  auto gn = goals(4);
  gn[2][0] = std::numeric_limits<float>::quiet_NaN();
  auto emb = ae.vq->embedding.clone();
  GoalAutoencoder::Pass p;
  EXPECT_FALSE(ae.forward(gn, rng, &p));
  EXPECT_FALSE(ae.vq->initialized());
  EXPECT_TRUE(torch::equal(emb, ae.vq->embedding));
}

TEST(GoalAutoencoder, EncodesWorldGoalsAndDecodesTheirCodes) {
  torch::manual_seed(2);
  GoalAutoencoder ae(2, small());
  Rng rng(5);
  GoalAutoencoder::Pass p;
  ASSERT_TRUE(ae.forward(goals(16), rng, &p));  // codebooks from real encodings
  auto center = torch::tensor({{1.0f, -2.0f}}), half = torch::tensor({{4.0f, 3.0f}});
  const std::vector<double> world = {1.0, -2.0, 5.0, 1.0, -3.0, -5.0};  // 3 goals
  std::vector<CodeTuple> batch;
  ae.encode(center, half, world.data(), 3, &batch);
  ASSERT_EQ(batch.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    // one goal goes through the loop path; it picks the batch path's codes here (no near-ties)
    std::vector<CodeTuple> one;
    ae.encode(center, half, world.data() + 2 * i, 1, &one);
    EXPECT_EQ(one[0], batch[i]) << "goal " << i;
    // its prototype: the codewords through the decoder, back in world units
    torch::NoGradGuard no_grad;
    auto idx = torch::tensor(std::vector<int64_t>(batch[i].begin(), batch[i].end())).view({1, -1});
    auto expect = ae.decoder->forward(ae.vq->embed(idx)) * half + center;
    auto got = ae.decode(center, half, batch[i]);
    ASSERT_EQ(got.size(), 2u);
    EXPECT_NEAR(got[0], expect[0][0].item<double>(), 1e-6);
    EXPECT_NEAR(got[1], expect[0][1].item<double>(), 1e-6);
  }
}

TEST(GoalAutoencoder, ArchiveRoundTrip) {
  torch::manual_seed(4);
  GoalAutoencoder a(2, small());
  Rng rng(6);
  GoalAutoencoder::Pass p;
  ASSERT_TRUE(a.forward(goals(16), rng, &p));
  torch::serialize::OutputArchive out;
  a.save(out);
  std::ostringstream os;
  out.save_to(os);

  torch::manual_seed(99);  // other initial weights, overwritten by the load
  GoalAutoencoder b(2, small());
  torch::serialize::InputArchive in;
  std::istringstream is(os.str());
  in.load_from(is);
  b.load(in);
  auto gn = goals(9);
  EXPECT_TRUE(torch::equal(a.quantize(gn), b.quantize(gn)));
  EXPECT_TRUE(b.vq->initialized());
}

}  // namespace
}  // namespace dgrl
