// GoalFeatures: the policy's view of observations and goals (normalization, the relative goal
// seen from each state, the bottleneck's z_q or decoded prototype), the one-row loop path equal
// to the tensor path, and the update's quantizer pass and batch features.
#include "learning/goal_features.h"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "learning/nets.h"
#include "test_util.h"

namespace dgrl {
namespace {

LowLevelSettings tiny(bool bottleneck, bool relative) {
  LowLevelSettings s;
  s.bottleneck = bottleneck;
  s.relative_goal = relative;
  s.vq.hidden = {16};
  s.vq.codes = 8;
  return s;
}

EnvSpec spec2d() {
  EnvSpec sp = toy_spec2d();
  sp.achieved_in_obs = 0;
  return sp;
}

// GoalFeatures over an autoencoder of its own (a learner's are over the agent's quantizer's)
struct OwnAutoencoder {
  OwnAutoencoder(const EnvSpec& spec, const LowLevelSettings& s) : own(spec.goal_dim, s.vq) {}
  GoalAutoencoder own;
};
struct Features : OwnAutoencoder, GoalFeatures {
  Features(const EnvSpec& spec, const LowLevelSettings& s)
      : OwnAutoencoder(spec, s), GoalFeatures(spec, s, own) {}
};

struct Mode {
  bool bottleneck, relative;
};
const Mode kModes[] = {{true, false}, {false, false}, {true, true}, {false, true}};

std::string name(const Mode& m) {
  return std::string(m.bottleneck ? "bottleneck" : "flat") + (m.relative ? " relative" : "");
}

TEST(GoalFeatures, FeatureSizeIsTheCodesOrTheGoal) {
  torch::manual_seed(1);
  EXPECT_EQ(Features(spec2d(), tiny(true, false)).feature_dim(), 2 * 4);  // G * group_dim
  EXPECT_EQ(Features(spec2d(), tiny(false, false)).feature_dim(), 2);
  EXPECT_EQ(Features(spec2d(), tiny(true, true)).feature_dim(), 2);  // a world-unit target
}

TEST(GoalFeatures, NormalizesGoalsAndHidesTheAchievedGoalFromARelativePolicy) {
  torch::manual_seed(1);
  Features rel(spec2d(), tiny(false, true)), abs_(spec2d(), tiny(false, false));
  auto g = torch::tensor({{-5.0f, 5.0f}, {0.0f, 2.5f}});
  EXPECT_TRUE(torch::allclose(rel.norm_goal(g), torch::tensor({{-1.0f, 1.0f}, {0.0f, 0.5f}})));
  auto o = torch::tensor({{5.0f, -5.0f, 3.0f, 1.5f}});
  EXPECT_TRUE(torch::allclose(rel.full_obs(o), torch::tensor({{1.0f, -1.0f, 1.0f, 0.5f}})));
  EXPECT_TRUE(torch::allclose(rel.view_obs(o), torch::tensor({{0.0f, 0.0f, 1.0f, 0.5f}})));
  EXPECT_TRUE(torch::equal(abs_.view_obs(o), abs_.full_obs(o)));
  // an env whose observation does not hold its achieved goal cannot have the relative goal
  EnvSpec none = toy_spec2d();
  EXPECT_THROW(Features(none, tiny(false, true)), Error);
}

TEST(GoalFeatures, ARelativeTargetIsSeenFromEachState) {
  torch::NoGradGuard no_grad;
  for (bool bottleneck : {true, false}) {
    SCOPED_TRACE(bottleneck);
    torch::manual_seed(2);
    Features f(spec2d(), tiny(bottleneck, true));
    auto gn = f.norm_goal(torch::tensor({{2.0f, -1.0f}}));
    auto part = f.goal_part(gn, f.quantized(gn));
    if (!bottleneck) {
      EXPECT_TRUE(torch::allclose(part, torch::tensor({{2.0f, -1.0f}})));
    }
    auto s1 = torch::tensor({{1.0f, 1.0f, 0.0f, 0.0f}}),
         s2 = torch::tensor({{-2.0f, 3.0f, 0.0f, 0.0f}});
    // HIRO's goal transition: g' = s + g - s'
    EXPECT_TRUE(
        torch::allclose(f.features(gn, s2), f.features(gn, s1) + (s1 - s2).narrow(1, 0, 2)));
  }
}

TEST(GoalFeatures, TheOneRowInputIsTheTensorPathsInput) {
  std::string nonfinite;
  torch::NoGradGuard no_grad;
  for (const Mode& m : kModes) {
    SCOPED_TRACE(name(m));
    torch::manual_seed(3);
    Features f(spec2d(), tiny(m.bottleneck, m.relative));
    Rng rng(4);
    torch::Tensor init = torch::rand({16, 2}) * 2 - 1;
    GoalFeatures::Pass p;
    ASSERT_TRUE(f.begin_pass(init, rng, &p, &nonfinite));  // fills the codebooks
    const double obs[4] = {1.5, -2.0, 0.3, -0.7};
    Subgoal goal;
    goal.goal = {3.0, 1.0};
    Subgoal code;
    code.is_code = true;
    std::vector<CodeTuple> codes;
    f.ae.encode(f.goal_center, f.goal_half, goal.goal.data(), 1, &codes);
    code.code = codes[0];
    code.goal = f.ae.decode(f.goal_center, f.goal_half, code.code);
    for (const Subgoal* sg : {&goal, &code}) {
      std::vector<float> row(static_cast<size_t>(4 + f.feature_dim()));
      f.row_input(obs, *sg, "test", row.data());
      auto o = to_tensor(obs, 1, 4);
      auto want = torch::cat({f.view_obs(o), f.subgoal_features(*sg, o)}, 1).contiguous();
      ASSERT_EQ(want.numel(), static_cast<int64_t>(row.size()));
      for (size_t i = 0; i < row.size(); ++i)
        EXPECT_NEAR(row[i], want.data_ptr<float>()[i], 1e-5) << i;
    }
    if (m.bottleneck) {
      Subgoal bad = code;
      bad.code = CodeTuple(1, 0);
      std::vector<float> row(static_cast<size_t>(4 + f.feature_dim()));
      EXPECT_EQ(error_of([&] { f.row_input(obs, bad, "Who::act", row.data()); }),
                "Who::act: a code tuple of 1 codes for 2 groups");
      bad.code = CodeTuple{0, 9};
      EXPECT_EQ(error_of([&] { f.row_input(obs, bad, "Who::act", row.data()); }),
                "Who::act: code 9 of group 1 is not in 0..7");
    }
  }
}

TEST(GoalFeatures, ThePassTrainsTheQuantizerOnlyWhenAsked) {
  std::string nonfinite;
  torch::manual_seed(5);
  Rng rng(6);
  auto gn = torch::rand({8, 2}) * 2 - 1;
  LowLevelSettings off = tiny(false, false);
  off.train_quantizer = false;
  Features quiet(spec2d(), off);
  GoalFeatures::Pass p;
  ASSERT_TRUE(quiet.begin_pass(gn, rng, &p, &nonfinite));
  EXPECT_FALSE(p.train);
  EXPECT_FALSE(quiet.ae.vq->initialized());
  EXPECT_EQ(quiet.restart_due(p, 200, rng), 0);
  // the bottleneck always trains it; a non-finite goal changes nothing
  Features f(spec2d(), tiny(true, false));
  auto bad = gn.clone();
  bad[0][0] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(f.begin_pass(bad, rng, &p, &nonfinite));
  EXPECT_EQ(nonfinite, "goal encoder output");
  EXPECT_FALSE(f.ae.vq->initialized());
  ASSERT_TRUE(f.begin_pass(gn, rng, &p, &nonfinite));
  EXPECT_TRUE(p.train);
  EXPECT_TRUE(torch::equal(p.loss, p.ae.loss));
}

TEST(GoalFeatures, BatchFeaturesCarryTheCriticsGradientOnlyWithCriticGrad) {
  std::string nonfinite;
  for (bool critic_grad : {false, true}) {
    SCOPED_TRACE(critic_grad);
    torch::manual_seed(7);
    LowLevelSettings s = tiny(true, false);
    s.vq.critic_grad = critic_grad;
    Features f(spec2d(), s);
    Rng rng(8);
    auto gn = torch::rand({8, 2}) * 2 - 1;
    auto o = torch::rand({8, 4}), o2 = torch::rand({8, 4});
    GoalFeatures::Pass p;
    ASSERT_TRUE(f.begin_pass(gn, rng, &p, &nonfinite));
    auto b = f.batch_features(gn, p, o, o2);
    EXPECT_EQ(b.at.requires_grad(), critic_grad);
    EXPECT_FALSE(b.at_d.requires_grad());
    EXPECT_FALSE(b.next_d.requires_grad());
    EXPECT_TRUE(torch::equal(b.at_d, b.next_d));  // an absolute goal is the same at s and s'
  }
  // a relative one is not, and carries no gradient
  torch::manual_seed(7);
  Features rel(spec2d(), tiny(true, true));
  Rng rng(8);
  auto gn = torch::rand({8, 2}) * 2 - 1;
  auto o = torch::rand({8, 4}), o2 = o + 1;
  GoalFeatures::Pass p;
  ASSERT_TRUE(rel.begin_pass(gn, rng, &p, &nonfinite));
  auto b = rel.batch_features(gn, p, o, o2);
  EXPECT_FALSE(b.at.requires_grad());
  EXPECT_TRUE(torch::allclose(b.next_d, b.at - 1));
}

}  // namespace
}  // namespace dgrl
