// DQNAgent: its TD step moves Q toward the target, it acts with valid indices (greedy,
// epsilon-greedy, batched), its archive round trip continues bit for bit, and make_low_level
// builds it for discrete envs alone.
#include "learning/dqn_agent.h"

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

LowLevelSettings tiny_dqn(bool bottleneck) {
  LowLevelSettings s = tiny_learner("dqn", bottleneck);
  s.actor_critic.critic_lr = 1e-3;
  return s;
}

using TestDQN = WithQuantizer<DQNAgent>;

// n transitions on the grid: random cells, action indices, rewards 0 or -1
Batch grid_batch(Rng& rng, int n) {
  Batch b;
  b.n = n;
  for (int i = 0; i < n; ++i) {
    for (auto* v : {&b.obs, &b.next_obs, &b.goal}) {
      v->push_back(static_cast<float>(rng.index(13)));
      v->push_back(static_cast<float>(rng.index(17)));
      v->push_back(static_cast<float>(rng.index(2)));
    }
    b.action.push_back(static_cast<float>(rng.index(4)));
    b.reward.push_back(rng.uniform() < 0.2 ? 0.0f : -1.0f);
  }
  return b;
}

TEST(DQNAgent, UpdateMovesTheTakenActionsQTowardItsTarget) {
  pin_compute_threads();
  for (bool bottleneck : {false, true}) {
    LowLevelSettings s = tiny_dqn(bottleneck);
    s.actor_critic.gamma = 0;  // the target is the reward itself: -1
    TestDQN a(grid_spec(), s, 3);
    Batch b;
    b.n = 16;
    for (int i = 0; i < b.n; ++i) {
      b.obs.insert(b.obs.end(), {4, 5, 0});
      b.next_obs.insert(b.next_obs.end(), {4, 6, 0});
      b.goal.insert(b.goal.end(), {2, 1, 1});
      b.action.push_back(3);
      b.reward.push_back(-1);
    }
    const double obs[3] = {4, 5, 0};
    Subgoal sg;
    sg.goal = {2, 1, 1};
    const double before = std::abs(a.q_values(obs, sg)[3] + 1.0);
    Rng rng(1);
    UpdateStats st = a.update(b, rng);
    EXPECT_TRUE(st.nonfinite.empty()) << st.nonfinite;
    const double after_one = std::abs(a.q_values(obs, sg)[3] + 1.0);
    EXPECT_LT(after_one, before) << "bottleneck " << bottleneck;
    for (int i = 0; i < 300; ++i) a.update(b, rng);
    EXPECT_LT(std::abs(a.q_values(obs, sg)[3] + 1.0), 0.05) << "bottleneck " << bottleneck;
    EXPECT_EQ(a.updates(), 301);
  }
}

TEST(DQNAgent, ActsWithValidIndices) {
  pin_compute_threads();
  LowLevelSettings s = tiny_dqn(true);
  s.dqn.epsilon = 1;  // every training action uniform
  TestDQN a(grid_spec(), s, 5);
  Rng data(2), rng(3);
  for (int i = 0; i < 5; ++i) a.update(grid_batch(data, 16), rng);
  std::set<int> sampled;
  std::vector<float> obs, goals;
  std::vector<double> greedy;
  for (int i = 0; i < 64; ++i) {
    const double o[3] = {static_cast<double>(data.index(13)), static_cast<double>(data.index(17)),
                         static_cast<double>(data.index(2))};
    Subgoal sg;
    sg.goal = {static_cast<double>(data.index(13)), static_cast<double>(data.index(17)), 1};
    double act = -1;
    a.act(o, sg, &act);
    const std::vector<double> q = a.q_values(o, sg);
    EXPECT_EQ(act, std::floor(act));
    ASSERT_GE(act, 0);
    ASSERT_LT(act, 4);
    for (double v : q) EXPECT_LE(v, q[static_cast<size_t>(act)]);  // the argmax
    greedy.push_back(act);
    double e = -1;
    EXPECT_TRUE(a.act_sample(o, sg, rng, &e));
    ASSERT_GE(e, 0);
    ASSERT_LT(e, 4);
    sampled.insert(static_cast<int>(e));
    obs.insert(obs.end(), o, o + 3);
    goals.insert(goals.end(), sg.goal.begin(), sg.goal.end());
  }
  EXPECT_EQ(sampled.size(), 4u);  // uniform draws reach every index
  std::vector<float> batch(64);
  a.act_batch(obs.data(), goals.data(), 64, batch.data());
  for (int i = 0; i < 64; ++i) EXPECT_EQ(batch[i], greedy[i]) << "row " << i;
  std::vector<float> dist(64);
  a.distance_batch(obs.data(), goals.data(), 64, dist.data());
  for (float d : dist) EXPECT_GE(d, 0);

  // epsilon 0: the sample is the greedy action
  LowLevelSettings g = tiny_dqn(false);
  g.dqn.epsilon = 0;
  TestDQN b(grid_spec(), g, 5);
  const double o[3] = {11, 7, 0};
  Subgoal sg;
  sg.goal = {6, 1, 0};
  double x = -1, y = -1;
  b.act(o, sg, &x);
  b.act_sample(o, sg, rng, &y);
  EXPECT_EQ(x, y);
}

TEST(DQNAgent, SaveLoadContinuesBitForBit) {
  pin_compute_threads();
  TestDQN a(grid_spec(), tiny_dqn(true), 5);
  Rng ra(1), data(2);
  for (int i = 0; i < 7; ++i) a.update(grid_batch(data, 16), ra);
  TestDQN b(grid_spec(), tiny_dqn(true), 999);  // other init, overwritten by load
  b.load(a.save(), "test");
  EXPECT_EQ(b.updates(), a.updates());
  Rng rb = ra;
  for (int i = 0; i < 4; ++i) {
    Batch batch = grid_batch(data, 16);
    UpdateStats x = a.update(batch, ra), y = b.update(batch, rb);
    EXPECT_EQ(x.critic_loss, y.critic_loss);
    EXPECT_EQ(x.q_mean, y.q_mean);
    EXPECT_EQ(x.vq_commit, y.vq_commit);
  }
  const double obs[3] = {8, 3, 1};
  Subgoal sg;
  sg.goal = {2, 1, 1};
  EXPECT_EQ(a.q_values(obs, sg), b.q_values(obs, sg));
  EXPECT_EQ(a.encode(sg.goal.data()), b.encode(sg.goal.data()));

  // the policy alone acts the same
  TestDQN c(grid_spec(), tiny_dqn(true), 77);
  const std::string policy = a.save_policy();
  EXPECT_LT(policy.size(), a.save().size());
  c.load(policy, "policy");
  EXPECT_EQ(a.q_values(obs, sg), c.q_values(obs, sg));

  // another learner's archive, or another action count, is a one-line error
  LowLevelSettings td3 = tiny_learner("td3", true);
  TestTD3 t(toy_spec2d(), td3, 1);
  const std::string err = error_of([&] { b.load(t.save(), "run/ckpt"); });
  EXPECT_NE(err.find("run/ckpt"), std::string::npos) << err;
  EXPECT_EQ(err.find('\n'), std::string::npos) << err;
  EnvSpec five = grid_spec();
  five.num_actions = 5;
  TestDQN d(five, tiny_dqn(true), 1);
  EXPECT_NE(error_of([&] { d.load(a.save(), "x"); }).find("actions"), std::string::npos);
}

TEST(DQNAgent, MakeLowLevelBuildsItForDiscreteEnvsAlone) {
  auto l = make_learner(grid_spec(), tiny_dqn(true), 1);
  EXPECT_NE(dynamic_cast<DQNAgent*>(l.low.get()), nullptr);
  EXPECT_NE(error_of([] {
              make_learner(grid_spec(), tiny_learner("td3", true), 1);
            }).find("low.algo: dqn"),
            std::string::npos);
  EXPECT_NE(error_of([] { make_learner(toy_spec2d(), tiny_dqn(true), 1); }).find("low.algo"),
            std::string::npos);
  // a replayed action outside the indices is refused, naming the learner
  TestDQN a(grid_spec(), tiny_dqn(false), 1);
  Rng data(1), rng(1);
  Batch b = grid_batch(data, 16);
  b.action[3] = 7;
  EXPECT_NE(error_of([&] { a.update(b, rng); }).find("DQNAgent::update"), std::string::npos);
}

}  // namespace
}  // namespace dgrl
