// GoalQuantizer: codes of goals in world units and the prototypes of codes, its statistics, the
// learner that trains it (the quantizer is the agent's, the learner only holds it), and the
// seeded stream that gives a learner over it the networks its seed has always had.
#include "learning/goal_quantizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/goal_autoencoder.h"
#include "learning/td3_agent.h"
#include "test_util.h"
#include "toy_batch.h"

namespace dgrl {
namespace {

// goals spread over the toy task's box [-5, 5]^2
std::vector<double> spread_goals(int n, Rng& rng) {
  std::vector<double> g(static_cast<size_t>(n) * 2);
  for (auto& v : g) v = rng.uniform(-5, 5);
  return g;
}

// the mean distance from each goal to its code's prototype
double mean_round_trip_error(const GoalQuantizer& q, const std::vector<double>& goals) {
  const int n = static_cast<int>(goals.size() / 2);
  std::vector<CodeTuple> codes;
  q.encode_batch(goals.data(), n, &codes);
  const std::vector<double> protos = q.prototypes(codes);
  double sum = 0;
  for (int i = 0; i < n; ++i)
    sum += std::hypot(protos[i * 2] - goals[i * 2], protos[i * 2 + 1] - goals[i * 2 + 1]);
  return sum / n;
}

TEST(GoalQuantizer, CodesAndPrototypesAgreeOneAtATimeAndInBatches) {
  const LowLevelSettings s = tiny_learner("td3", true);
  auto q = make_goal_quantizer(toy_spec2d(), s.vq, 3);
  EXPECT_EQ(q->goal_dim(), 2);
  EXPECT_EQ(q->settings().groups, 2);
  TD3Agent low(toy_spec2d(), s, *q);  // fills the codebooks on its first update
  Rng rng(1), data(2);
  low.update(toy_batch(data, 16), rng);
  const std::vector<double> goals = spread_goals(9, rng);
  std::vector<CodeTuple> batch;
  q->encode_batch(goals.data(), 9, &batch);
  ASSERT_EQ(batch.size(), 9u);
  const std::vector<double> protos = q->prototypes(batch);
  ASSERT_EQ(protos.size(), 18u);
  for (int i = 0; i < 9; ++i) {
    const CodeTuple one = q->encode(goals.data() + 2 * i);  // the planner's one-row path
    EXPECT_EQ(one, batch[i]) << i;
    ASSERT_EQ(one.size(), 2u);
    for (int32_t c : one) EXPECT_TRUE(c >= 0 && c < 8) << c;
    const Vec p = q->decode(one);
    ASSERT_EQ(p.size(), 2u);
    EXPECT_NEAR(p[0], protos[i * 2], 1e-5);
    EXPECT_NEAR(p[1], protos[i * 2 + 1], 1e-5);
  }
  EXPECT_TRUE(q->prototypes({}).empty());
}

TEST(GoalQuantizer, TrainingThroughTheLearnerBringsPrototypesCloserToTheirGoals) {
  const LowLevelSettings s = tiny_learner("td3", true);
  auto q = make_goal_quantizer(toy_spec2d(), s.vq, 4);
  TD3Agent low(toy_spec2d(), s, *q);
  Rng rng(5), data(6), probe(7);
  const std::vector<double> goals = spread_goals(200, probe);
  low.update(toy_batch(data, 16), rng);
  const double before = mean_round_trip_error(*q, goals);
  for (int i = 0; i < 300; ++i) low.update(toy_batch(data, 64), rng);
  const double after = mean_round_trip_error(*q, goals);
  EXPECT_LT(after, before);
  // 2 groups of 8 codes cover the box more finely than its centre does (mean distance ~3.8)
  EXPECT_LT(after, 3.0);
}

TEST(GoalQuantizer, TheLearnersUpdateMovesTheQuantizerItHolds) {
  const LowLevelSettings s = tiny_learner("td3", true);
  auto q = make_goal_quantizer(toy_spec2d(), s.vq, 8);
  auto& ae = dynamic_cast<TorchGoalQuantizer&>(*q).autoencoder();
  const torch::Tensor enc = ae.encoder->parameters()[0].clone();
  EXPECT_FALSE(ae.vq->initialized());
  const VQStats none = q->stats();
  ASSERT_EQ(none.used_codes.size(), 2u);
  ASSERT_EQ(none.perplexity.size(), 2u);
  TD3Agent low(toy_spec2d(), s, *q);
  Rng rng(9), data(10);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(low.update(toy_batch(data, 16), rng).nonfinite, "");
  EXPECT_TRUE(ae.vq->initialized());
  EXPECT_FALSE(torch::equal(enc, ae.encoder->parameters()[0]));
  const VQStats vs = q->stats();
  for (int g = 0; g < 2; ++g) {
    EXPECT_GE(vs.used_codes[g], 1);
    EXPECT_LE(vs.used_codes[g], 8);
    EXPECT_GE(vs.perplexity[g], 1.0 - 1e-9);
    EXPECT_LE(vs.perplexity[g], 8.0 + 1e-9);
  }
  // a non-finite batch changes neither the learner nor the quantizer
  const torch::Tensor codebook = ae.vq->embedding.clone();
  const torch::Tensor enc_now = ae.encoder->parameters()[0].clone();
  Batch bad = toy_batch(data, 16);
  bad.goal[0] = std::nanf("");
  EXPECT_NE(low.update(bad, rng).nonfinite, "");
  EXPECT_TRUE(torch::equal(codebook, ae.vq->embedding));
  EXPECT_TRUE(torch::equal(enc_now, ae.encoder->parameters()[0]));
  // without the bottleneck and without train_quantizer the learner leaves it alone
  LowLevelSettings flat = tiny_learner("td3", false);
  flat.train_quantizer = false;
  auto q2 = make_goal_quantizer(toy_spec2d(), flat.vq, 8);
  auto& ae2 = dynamic_cast<TorchGoalQuantizer&>(*q2).autoencoder();
  const torch::Tensor enc2 = ae2.encoder->parameters()[0].clone();
  TD3Agent quiet(toy_spec2d(), flat, *q2);
  quiet.update(toy_batch(data, 16), rng);
  EXPECT_TRUE(torch::equal(enc2, ae2.encoder->parameters()[0]));
  EXPECT_FALSE(ae2.vq->initialized());
}

TEST(GoalQuantizer, ALearnerOverItDrawsTheNetworksOfItsSeedWhateverWasBuiltBetween) {
  const LowLevelSettings s = tiny_learner("td3", true);
  auto qa = make_goal_quantizer(toy_spec2d(), s.vq, 11);
  auto qb = make_goal_quantizer(toy_spec2d(), s.vq, 11);
  auto other = make_goal_quantizer(toy_spec2d(), s.vq, 12);  // draws in between
  TD3Agent a(toy_spec2d(), s, *qa);
  TD3Agent b(toy_spec2d(), s, *qb);
  EXPECT_EQ(a.save(), b.save());
  TD3Agent c(toy_spec2d(), s, *other);
  EXPECT_NE(a.save(), c.save());
}

TEST(GoalQuantizer, ACodeThatDoesNotFitIsAOneLineError) {
  const LowLevelSettings s = tiny_learner("td3", true);
  auto q = make_goal_quantizer(toy_spec2d(), s.vq, 1);
  EXPECT_EQ(error_of([&] { q->decode({1}); }),
            "goal quantizer: code 1 has 1 codes; the quantizer has 2 groups");
  const std::vector<CodeTuple> outside = {{0, 1}, {0, 8}};
  EXPECT_EQ(error_of([&] { q->prototypes(outside); }),
            "goal quantizer: code 0-8: 8 is not in 0..7");
  // a learner over a quantizer of other settings
  LowLevelSettings wide = s;
  wide.vq.groups = 3;
  const std::string mismatch = error_of([&] { TD3Agent(toy_spec2d(), wide, *q); });
  EXPECT_EQ(mismatch.rfind("low.vq: ", 0), 0u) << mismatch;
}

}  // namespace
}  // namespace dgrl
