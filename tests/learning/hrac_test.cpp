// HRACManager: bounded proposals, HIRO's off-policy correction against a real low level, the
// adjacency network's contrastive training, and exact save/load.
#include "learning/hrac.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/td3_agent.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

// dense rewards on a larger square: the manager's tests read reward magnitudes
EnvSpec spec2d() {
  EnvSpec s = toy_spec2d(10);
  s.sparse_reward = false;
  return s;
}

HRACSettings tiny() {
  HRACSettings h;
  h.k = 5;
  h.scale = 4;
  h.hidden = {32, 32};
  h.batch_size = 16;
  h.adj_hidden = 32;
  h.adj_embedding = 8;
  h.adj_epochs = 20;
  h.adj_pairs_per_epoch = 1024;
  h.adj_interval = 100;
  return h;
}

LowLevelSettings tiny_low() {
  LowLevelSettings s;
  s.actor_critic.hidden = {32, 32};
  s.vq.hidden = {16};
  s.vq.codes = 8;
  return s;
}

// A segment whose actions the low level `low` produced while chasing ag0 + true_sg; the stored
// subgoal is `stored` (what an older manager asked for).
ManagerSegment segment(const LowLevelAgent& low, Rng& rng, int k, const Vec& true_sg,
                       const Vec& stored) {
  ManagerSegment s;
  s.steps = k;
  s.ag0 = {rng.uniform(-5, 5), rng.uniform(-5, 5)};
  s.obs0 = {s.ag0[0], s.ag0[1], 0, 0};
  s.goal = {rng.uniform(-5, 5), rng.uniform(-5, 5)};
  s.subgoal = stored;
  std::vector<float> obs, goals, acts(2 * k);
  for (int t = 0; t < k; ++t) {
    double o[4] = {s.ag0[0] + 0.1 * t, s.ag0[1], rng.uniform(-1, 1), rng.uniform(-1, 1)};
    for (double v : o) {
      s.obs.push_back(v);
      obs.push_back(static_cast<float>(v));
    }
    goals.push_back(static_cast<float>(s.ag0[0] + true_sg[0]));
    goals.push_back(static_cast<float>(s.ag0[1] + true_sg[1]));
  }
  low.act_batch(obs.data(), goals.data(), k, acts.data());
  for (float a : acts) s.actions.push_back(a);
  s.ag_end = {s.ag0[0] + true_sg[0], s.ag0[1] + true_sg[1]};
  s.obs_end = {s.ag_end[0], s.ag_end[1], 0, 0};
  s.reward = -1;
  return s;
}

TEST(HRACManager, ProposalsStayWithinTheScale) {
  HRACManager m(spec2d(), tiny(), 1);
  Rng rng(2);
  for (int i = 0; i < 50; ++i) {
    double obs[4] = {rng.uniform(-9, 9), rng.uniform(-9, 9), 0, 0}, goal[2] = {3, -3};
    for (Rng* r : {static_cast<Rng*>(nullptr), &rng}) {
      Vec sg = m.propose(obs, goal, r);
      ASSERT_EQ(sg.size(), 2u);
      for (double v : sg) EXPECT_LE(std::abs(v), 4.0 + 1e-6);
    }
  }
  HRACManager same(spec2d(), tiny(), 1);
  double obs[4] = {1, 2, 0, 0}, goal[2] = {3, -3};
  EXPECT_EQ(m.propose(obs, goal, nullptr), same.propose(obs, goal, nullptr));
}

TEST(HRACManager, OffPolicyCorrectionRelabelsWhatTheLowLevelActuallyChased) {
  pin_compute_threads();
  // raw goals: an untrained quantizer would map most candidates to one code, making them tie
  LowLevelSettings ls = tiny_low();
  ls.bottleneck = false;
  TestTD3 low(spec2d(), ls, 3);
  Rng rng(4);
  HRACSettings h = tiny();
  HRACManager m(spec2d(), h, 5);
  // stored subgoals point the other way from what the low level chased: the achieved difference
  // (a candidate) explains the actions exactly, so the correction replaces every stored subgoal
  for (int i = 0; i < 40; ++i) {
    Vec true_sg = {rng.uniform(1, 3), rng.uniform(1, 3)};
    m.add_segment(segment(low, rng, h.k, true_sg, {-true_sg[0], -true_sg[1]}));
  }
  ManagerStats st = m.update(low, rng);
  EXPECT_TRUE(st.nonfinite.empty());
  EXPECT_LT(st.correction_kept, 0.2);
  // when the stored subgoal is the one chased (and the agent fell short of it, so the achieved
  // difference is another candidate), the correction keeps it: it scores 0, the best
  HRACManager keep(spec2d(), h, 5);
  for (int i = 0; i < 40; ++i) {
    Vec true_sg = {rng.uniform(1, 3), rng.uniform(1, 3)};
    ManagerSegment s = segment(low, rng, h.k, true_sg, true_sg);
    s.ag_end = {s.ag0[0] + 0.3 * true_sg[0], s.ag0[1] + 0.3 * true_sg[1]};
    keep.add_segment(s);
  }
  EXPECT_GT(keep.update(low, rng).correction_kept, 0.8);
}

TEST(HRACManager, UpdatesNeedABatchAndRejectLongSegments) {
  TestTD3 low(spec2d(), tiny_low(), 3);
  HRACManager m(spec2d(), tiny(), 5);
  Rng rng(1);
  EXPECT_EQ(m.update(low, rng).critic_loss, 0);  // fewer transitions than a batch: no-op
  EXPECT_EQ(m.updates(), 0);
  ManagerSegment s = segment(low, rng, 5, {1, 1}, {1, 1});
  s.steps = 6;
  EXPECT_THROW(m.add_segment(s), Error);
}

// Both ways of drawing an epoch's pairs separate near cells from far ones: HRAC's MetricDataset
// (every pair of seen cells once per epoch, adj_pairs_per_epoch 0, the default) and the sampled
// deviation (N drawn pairs, half adjacent).
TEST(HRACManager, AdjacencyNetworkSeparatesFarCellsFromNearOnes) {
  pin_compute_threads();
  // {pairs per epoch, epochs}: 19 cells give 171 pairs, 3 batches an epoch, so more epochs
  for (const auto& [pairs, epochs] : {std::pair<int, int>{1024, 20}, {0, 150}}) {
    HRACSettings h = tiny();
    h.adj_pairs_per_epoch = pairs;
    h.adj_epochs = epochs;
    HRACManager m(spec2d(), h, 6);
    // walks along y = 0, 0.5 per step: cells within k - 1 = 4 steps (2 units) are adjacent
    std::vector<double> walk;
    for (int t = 0; t <= 36; ++t) {
      walk.push_back(-9 + 0.5 * t);
      walk.push_back(0);
    }
    for (int rep = 0; rep < 3; ++rep) m.add_trajectory(walk, 37);
    EXPECT_TRUE(m.adjacency_due());
    Rng rng(7);
    ManagerStats st = m.train_adjacency(rng);
    EXPECT_TRUE(st.nonfinite.empty());
    EXPECT_TRUE(m.adjacency_trained());
    EXPECT_FALSE(m.adjacency_due());
    double a[4] = {-4, 0, -4, 0}, b[4] = {-3, 0, 5, 0}, d[2];
    m.adjacency_distance(a, b, 2, d);
    EXPECT_LT(d[0], h.adj_margin_pos + 0.1) << pairs;  // 1 unit apart: adjacent
    EXPECT_GT(d[1], h.adj_margin_neg - 0.1) << pairs;  // 9 units apart: not
  }
}

// HRAC passes the adjacency network to the manager's actor from step 0: the constraint term is
// there before any adjacency training, unless the (deviating) adj_wait_for_training is set.
TEST(HRACManager, TheAdjacencyConstraintAppliesFromTheFirstUpdate) {
  pin_compute_threads();
  LowLevelSettings ls = tiny_low();
  TestTD3 low(spec2d(), ls, 3);
  for (bool wait : {false, true}) {
    HRACSettings h = tiny();
    h.adj_wait_for_training = wait;
    h.adj_coeff = 1;
    // zero margins: any embedding distance between ag and ag + subgoal is penalized
    h.adj_margin_pos = 0;
    h.adj_margin_neg = 0;
    HRACManager m(spec2d(), h, 4);
    Rng rng(5);
    for (int i = 0; i < 40; ++i) m.add_segment(segment(low, rng, h.k, {3, -3}, {3, -3}));
    ManagerStats st = m.update(low, rng);
    EXPECT_FALSE(m.adjacency_trained());
    if (wait)
      EXPECT_EQ(st.adj_loss, 0.0);
    else
      EXPECT_GT(st.adj_loss, 0.0);
  }
}

TEST(HRACManager, SaveLoadContinuesBitForBit) {
  pin_compute_threads();
  TestTD3 low(spec2d(), tiny_low(), 3);
  HRACSettings h = tiny();
  HRACManager a(spec2d(), h, 8);
  Rng data(9);
  for (int i = 0; i < 30; ++i)
    a.add_segment(segment(low, data, h.k, {1, 2}, {data.uniform(-4, 4), data.uniform(-4, 4)}));
  std::vector<double> walk;
  for (int t = 0; t < 120; ++t) walk.insert(walk.end(), {-5 + 0.1 * t, 1.0});
  a.add_trajectory(walk, 120);
  Rng ra(10);
  a.train_adjacency(ra);
  for (int i = 0; i < 3; ++i) a.update(low, ra);
  HRACManager b(spec2d(), h, 999);
  b.load(a.save(), "test");
  Rng rb = ra;
  for (int i = 0; i < 4; ++i) {
    ManagerStats sa = a.update(low, ra), sb = b.update(low, rb);
    EXPECT_EQ(sa.critic_loss, sb.critic_loss);
    EXPECT_EQ(sa.actor_loss, sb.actor_loss);
    EXPECT_EQ(sa.adj_loss, sb.adj_loss);
  }
  double obs[4] = {1, 2, 0, 0}, goal[2] = {3, -3};
  EXPECT_EQ(a.propose(obs, goal, nullptr), b.propose(obs, goal, nullptr));
  EXPECT_EQ(a.transitions(), b.transitions());
  HRACSettings other = h;
  other.hidden = {16};
  HRACManager c(spec2d(), other, 8);
  EXPECT_THROW(c.load(a.save(), "ckpt"), Error);
}

TEST(HRACManager, APolicyOnlyImageProposesAsTheManagerWithoutItsReplay) {
  pin_compute_threads();
  TestTD3 low(spec2d(), tiny_low(), 3);
  HRACSettings h = tiny();
  HRACManager a(spec2d(), h, 8);
  Rng data(9);
  for (int i = 0; i < 30; ++i)
    a.add_segment(segment(low, data, h.k, {1, 2}, {data.uniform(-4, 4), data.uniform(-4, 4)}));
  Rng ra(10);
  for (int i = 0; i < 3; ++i) a.update(low, ra);
  const std::string policy = a.save_policy();
  EXPECT_LT(policy.size(), a.save().size());
  HRACManager b(spec2d(), h, 999);
  b.load(policy, "model");
  double obs[4] = {1, 2, 0, 0}, goal[2] = {3, -3};
  EXPECT_EQ(a.propose(obs, goal, nullptr), b.propose(obs, goal, nullptr));
  EXPECT_EQ(b.updates(), a.updates());
  EXPECT_EQ(b.transitions(), 0);  // nothing to train on
}

TEST(HRACManager, LoadOfAnotherConfigIsOneErrorLine) {
  HRACManager a(spec2d(), tiny(), 1);
  HRACSettings wide = tiny();
  wide.hidden = {64, 64};
  for (const std::string& bytes : {a.save(), a.save_policy()}) {
    HRACManager b(spec2d(), wide, 1);  // a failed load leaves a learner half-read
    const std::string what = error_of([&] { b.load(bytes, "run/ckpt_7.bin"); });
    EXPECT_EQ(what.rfind("run/ckpt_7.bin: HRAC manager state does not match this config "
                         "('actor.0.weight' has shape [32, ",
                         0),
              0u)
        << what;
  }
}

}  // namespace
}  // namespace dgrl
