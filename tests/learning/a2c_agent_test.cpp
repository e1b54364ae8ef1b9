// A2CAgent: HRAC's segment returns, a policy that learns which action its episodes reward, valid
// indices from every way of acting, an archive round trip that continues bit for bit, and
// make_low_level's checks.
#include "learning/a2c_agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

LowLevelSettings tiny_a2c(bool bottleneck) {
  LowLevelSettings s = tiny_learner("a2c", bottleneck);
  s.actor_critic.actor_lr = 3e-3;
  s.a2c.horizon = 4;
  return s;
}

using TestA2C = WithQuantizer<A2CAgent>;

TEST(A2CAgent, SegmentReturnsStopAtEachSegmentsEnd) {
  // HRAC's compute_return with horizon 3 over 7 rewards: segments [0, 3), [3, 6), [6, 7)
  const std::vector<double> r = {1, 0, 1, 0, 1, 1, 1};
  const std::vector<double> R = segment_returns(r, 0.5, 3);
  const std::vector<double> want = {
      1 + 0.5 * (0 + 0.5 * 1), 0 + 0.5 * 1, 1, 0 + 0.5 * (1 + 0.5 * 1), 1 + 0.5 * 1, 1, 1};
  ASSERT_EQ(R.size(), want.size());
  for (size_t t = 0; t < R.size(); ++t) EXPECT_DOUBLE_EQ(R[t], want[t]) << t;
  // horizon 1: each return is its reward
  EXPECT_EQ(segment_returns(r, 0.9, 1), r);
}

// An episode of n steps from one cell toward one subgoal, acting by sampling the policy: the
// subgoal counts as reached (reward 0, else -1) exactly when the action taken was `good`.
Batch bandit_episode(A2CAgent& a, Rng& rng, int n, int good) {
  Batch b;
  b.n = n;
  const double o[3] = {4, 5, 0};
  Subgoal sg;
  sg.goal = {4, 6, 0};
  for (int t = 0; t < n; ++t) {
    double act = -1;
    a.act_sample(o, sg, rng, &act);
    b.obs.insert(b.obs.end(), {4, 5, 0});
    b.next_obs.insert(b.next_obs.end(), {4, 5, 0});
    b.goal.insert(b.goal.end(), {4, 6, 0});
    b.action.push_back(static_cast<float>(act));
    b.reward.push_back(static_cast<int>(act) == good ? 0.0f : -1.0f);
  }
  return b;
}

TEST(A2CAgent, LearnsTheActionItsEpisodesReward) {
  pin_compute_threads();
  for (bool bottleneck : {false, true}) {
    TestA2C a(grid_spec(), tiny_a2c(bottleneck), 3);
    const double o[3] = {4, 5, 0};
    Subgoal sg;
    sg.goal = {4, 6, 0};
    const double before = a.probabilities(o, sg)[2];
    EXPECT_GT(before, 0.1);
    EXPECT_LT(before, 0.5);
    Rng rng(1);
    for (int ep = 0; ep < 150; ++ep) {
      UpdateStats st = a.update(bandit_episode(a, rng, 20, 2), rng);
      ASSERT_TRUE(st.nonfinite.empty()) << st.nonfinite;
    }
    EXPECT_GT(a.probabilities(o, sg)[2], 0.9) << "bottleneck " << bottleneck;
    EXPECT_EQ(a.updates(), 150);
    double greedy = -1;
    a.act(o, sg, &greedy);
    EXPECT_EQ(greedy, 2);
  }
}

TEST(A2CAgent, ActsWithValidIndices) {
  pin_compute_threads();
  TestA2C a(grid_spec(), tiny_a2c(true), 5);
  Rng data(2), rng(3);
  std::set<int> sampled;
  std::vector<float> obs, goals;
  std::vector<double> greedy;
  for (int i = 0; i < 64; ++i) {
    const double o[3] = {static_cast<double>(data.index(13)), static_cast<double>(data.index(17)),
                         static_cast<double>(data.index(2))};
    Subgoal sg;
    sg.goal = {static_cast<double>(data.index(13)), static_cast<double>(data.index(17)), 1};
    const std::vector<double> p = a.probabilities(o, sg);
    double sum = 0;
    for (double v : p) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-9);
    double act = -1;
    a.act(o, sg, &act);
    ASSERT_GE(act, 0);
    ASSERT_LT(act, 4);
    for (double v : p) EXPECT_LE(v, p[static_cast<size_t>(act)]);  // the most probable
    greedy.push_back(act);
    for (int k = 0; k < 8; ++k) {
      double e = -1;
      EXPECT_TRUE(a.act_sample(o, sg, rng, &e));
      ASSERT_EQ(e, std::floor(e));
      ASSERT_GE(e, 0);
      ASSERT_LT(e, 4);
      sampled.insert(static_cast<int>(e));
    }
    obs.insert(obs.end(), o, o + 3);
    goals.insert(goals.end(), sg.goal.begin(), sg.goal.end());
  }
  EXPECT_EQ(sampled.size(), 4u);  // an untrained policy samples every index
  std::vector<float> batch(64);
  a.act_batch(obs.data(), goals.data(), 64, batch.data());
  for (int i = 0; i < 64; ++i) EXPECT_EQ(batch[i], greedy[i]) << "row " << i;
  std::vector<float> dist(64);
  EXPECT_NE(error_of([&] {
              a.distance_batch(obs.data(), goals.data(), 64, dist.data());
            }).find("graph.edge_cost"),
            std::string::npos);
}

TEST(A2CAgent, SaveLoadContinuesBitForBit) {
  pin_compute_threads();
  TestA2C a(grid_spec(), tiny_a2c(true), 5);
  Rng ra(1);
  for (int i = 0; i < 5; ++i) a.update(bandit_episode(a, ra, 12, 1), ra);
  TestA2C b(grid_spec(), tiny_a2c(true), 999);  // other init, overwritten by load
  b.load(a.save(), "test");
  EXPECT_EQ(b.updates(), a.updates());
  Rng rb = ra;
  for (int i = 0; i < 4; ++i) {
    Rng episode_rng(100 + i);
    Batch ep = bandit_episode(a, episode_rng, 12, 1);
    UpdateStats x = a.update(ep, ra), y = b.update(ep, rb);
    EXPECT_EQ(x.critic_loss, y.critic_loss);
    EXPECT_EQ(x.actor_loss, y.actor_loss);
    EXPECT_EQ(x.q_mean, y.q_mean);
    EXPECT_EQ(x.vq_commit, y.vq_commit);
  }
  const double obs[3] = {8, 3, 1};
  Subgoal sg;
  sg.goal = {2, 1, 1};
  EXPECT_EQ(a.probabilities(obs, sg), b.probabilities(obs, sg));
  EXPECT_EQ(a.encode(sg.goal.data()), b.encode(sg.goal.data()));

  TestA2C c(grid_spec(), tiny_a2c(true), 77);
  const std::string policy = a.save_policy();
  EXPECT_LT(policy.size(), a.save().size());
  c.load(policy, "policy");
  EXPECT_EQ(a.probabilities(obs, sg), c.probabilities(obs, sg));

  // a DQN learner's archive is a one-line error naming its source
  const std::string err = error_of([&] {
    LowLevelSettings d = tiny_learner("dqn", true);
    auto dqn = make_learner(grid_spec(), d, 1);
    b.load(dqn->save(), "run/ckpt");
  });
  EXPECT_NE(err.find("run/ckpt"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
}

TEST(A2CAgent, MakeLowLevelBuildsItForSparseDiscreteEnvsAlone) {
  auto l = make_learner(grid_spec(), tiny_a2c(false), 1);
  EXPECT_NE(dynamic_cast<A2CAgent*>(l.low.get()), nullptr);
  EXPECT_TRUE(l->on_policy());
  EXPECT_FALSE(make_learner(grid_spec(), tiny_learner("dqn", false), 1)->on_policy());
  EXPECT_NE(error_of([] { make_learner(toy_spec2d(), tiny_a2c(false), 1); }).find("low.algo"),
            std::string::npos);
  EnvSpec dense = grid_spec();
  dense.sparse_reward = false;
  EXPECT_NE(error_of([&] { make_learner(dense, tiny_a2c(false), 1); }).find("dense"),
            std::string::npos);
  // a replayed action outside the indices is refused, naming the learner
  TestA2C a(grid_spec(), tiny_a2c(false), 1);
  Rng rng(1);
  Batch b = bandit_episode(a, rng, 8, 0);
  b.action[3] = 7;
  EXPECT_NE(error_of([&] { a.update(b, rng); }).find("A2CAgent::update"), std::string::npos);
}

}  // namespace
}  // namespace dgrl
