// RISAgent (algos "sac" and "ris"): seeded construction, exact save/load, non-finite guards, the
// high-level policy's advantage-weighted training, and make_low_level's dispatch.
#include "learning/ris_agent.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/td3_agent.h"
#include "learning/threads.h"
#include "test_util.h"
#include "toy_batch.h"

namespace dgrl {
namespace {

EnvSpec spec2d() { return toy_spec2d(); }

Batch random_batch(Rng& rng, int n) { return toy_batch(rng, n, /*with_candidates=*/true); }

const double kObs[4] = {1, 2, 0, 0};
const double kGoal[2] = {3, -1};

std::vector<double> action_of(const RISAgent& a) {
  double act[2];
  Subgoal sg;
  sg.goal = {kGoal[0], kGoal[1]};
  a.act(kObs, sg, act);
  return {act[0], act[1]};
}

struct Case {
  const char* algo;
  bool bottleneck;
};
const Case kCases[] = {{"sac", true}, {"sac", false}, {"ris", true}, {"ris", false}};

TEST(RISAgent, SameSeedSameUpdates) {
  pin_compute_threads();
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.algo) + (c.bottleneck ? " bottleneck" : " flat"));
    TestRIS a(spec2d(), tiny_learner(c.algo, c.bottleneck), 11),
        b(spec2d(), tiny_learner(c.algo, c.bottleneck), 11);
    Rng ra(1), rb(1), data(2);
    for (int i = 0; i < 4; ++i) {
      Batch batch = random_batch(data, 16);
      UpdateStats x = a.update(batch, ra), y = b.update(batch, rb);
      EXPECT_EQ(x.nonfinite, "");
      EXPECT_EQ(x.critic_loss, y.critic_loss);
      EXPECT_EQ(x.actor_loss, y.actor_loss);
      EXPECT_EQ(x.vq_recon, y.vq_recon);
      EXPECT_EQ(a.last_stats().high_loss, b.last_stats().high_loss);
      EXPECT_EQ(a.last_stats().alpha, b.last_stats().alpha);
    }
    EXPECT_EQ(action_of(a), action_of(b));
    EXPECT_EQ(a.predict_subgoal(kObs, kGoal), b.predict_subgoal(kObs, kGoal));
  }
}

TEST(RISAgent, TrainingActionsSampleTheGaussianPolicyReproducibly) {
  for (const char* algo : {"sac", "ris"}) {
    TestRIS a(spec2d(), tiny_learner(algo, true), 3);
    double obs[4] = {1, -2, 0.5, 0}, mean[2], x[2], y[2], z[2];
    Subgoal sg;
    sg.goal = {2, 3};
    a.act(obs, sg, mean);
    Rng r1(4), r2(4);
    ASSERT_TRUE(a.act_sample(obs, sg, r1, x));
    ASSERT_TRUE(a.act_sample(obs, sg, r2, y));
    EXPECT_EQ(x[0], y[0]);  // same stream, same action
    EXPECT_EQ(x[1], y[1]);
    ASSERT_TRUE(a.act_sample(obs, sg, r1, z));
    EXPECT_TRUE(z[0] != x[0] || z[1] != x[1]);        // the stream moves on
    EXPECT_TRUE(x[0] != mean[0] || x[1] != mean[1]);  // not the deterministic action
    for (double v : {x[0], x[1], z[0], z[1]}) EXPECT_LE(std::abs(v), 1.0);
  }
  // TD3 explores with the trainer's Gaussian noise instead
  LowLevelSettings t = tiny_learner("td3", true);
  auto td3 = make_learner(spec2d(), t, 3);
  double obs[4] = {0, 0, 0, 0}, a[2] = {7, 7};
  Subgoal sg;
  sg.goal = {1, 1};
  Rng r(1);
  EXPECT_FALSE(td3->act_sample(obs, sg, r, a));
  EXPECT_EQ(a[0], 7);
}

TEST(RISAgent, SaveLoadContinuesBitForBit) {
  pin_compute_threads();
  for (const char* algo : {"sac", "ris"}) {
    SCOPED_TRACE(algo);
    TestRIS a(spec2d(), tiny_learner(algo, true), 5);
    Rng ra(1), data(2);
    for (int i = 0; i < 5; ++i) a.update(random_batch(data, 16), ra);
    std::string img = a.save();
    TestRIS b(spec2d(), tiny_learner(algo, true), 999);  // other init, overwritten by load
    b.load(img, "test");
    EXPECT_EQ(b.updates(), a.updates());
    Rng rb = ra;
    for (int i = 0; i < 4; ++i) {
      Batch batch = random_batch(data, 16);
      UpdateStats x = a.update(batch, ra), y = b.update(batch, rb);
      EXPECT_EQ(x.critic_loss, y.critic_loss);
      EXPECT_EQ(x.actor_loss, y.actor_loss);
      EXPECT_EQ(x.vq_commit, y.vq_commit);
      EXPECT_EQ(a.last_stats().alpha, b.last_stats().alpha);
      EXPECT_EQ(a.last_stats().high_loss, b.last_stats().high_loss);
    }
    EXPECT_EQ(action_of(a), action_of(b));
    EXPECT_EQ(a.predict_subgoal(kObs, kGoal), b.predict_subgoal(kObs, kGoal));
  }
}

TEST(RISAgent, APolicyOnlyImageActsAsTheLearner) {
  pin_compute_threads();
  for (const char* algo : {"sac", "ris"}) {
    SCOPED_TRACE(algo);
    TestRIS a(spec2d(), tiny_learner(algo, true), 5);
    Rng ra(1), data(2);
    for (int i = 0; i < 5; ++i) a.update(random_batch(data, 16), ra);
    const std::string policy = a.save_policy();
    EXPECT_LT(policy.size(), a.save().size() / 2);
    TestRIS b(spec2d(), tiny_learner(algo, true), 999);
    b.load(policy, "model");
    EXPECT_EQ(b.updates(), a.updates());
    EXPECT_EQ(action_of(a), action_of(b));
    EXPECT_EQ(a.predict_subgoal(kObs, kGoal), b.predict_subgoal(kObs, kGoal));
    Rng rb(3);
    EXPECT_TRUE(b.update(random_batch(data, 16), rb).nonfinite.empty());
  }
}

TEST(RISAgent, NonFiniteUpdatesAreReportedAndNotApplied) {
  pin_compute_threads();
  for (const char* algo : {"sac", "ris"}) {
    SCOPED_TRACE(algo);
    TestRIS a(spec2d(), tiny_learner(algo, true), 5);
    Rng ra(1), data(2);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(a.update(random_batch(data, 16), ra).nonfinite, "");
    const long long updates = a.updates();
    const std::string before = a.save();
    const std::vector<double> act_before = action_of(a);
    const Vec sub_before = a.predict_subgoal(kObs, kGoal);

    Batch nan_input = random_batch(data, 16);
    nan_input.reward[3] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_NE(a.update(nan_input, ra).nonfinite.find("batch input"), std::string::npos);
    if (std::string(algo) == "ris") {
      Batch nan_cand = random_batch(data, 16);
      nan_cand.cand_goal[5] = std::numeric_limits<float>::infinity();
      EXPECT_EQ(a.update(nan_cand, ra).nonfinite, "batch input (subgoal candidate)");
    }
    // finite inputs whose activations overflow float: the loss is caught before any step
    Batch huge = random_batch(data, 16);
    for (auto& v : huge.obs) v = 1e30f;
    std::string what = a.update(huge, ra).nonfinite;
    EXPECT_TRUE(what == "critic loss" || what == "critic gradient") << what;

    EXPECT_EQ(a.updates(), updates);
    EXPECT_EQ(action_of(a), act_before);
    EXPECT_EQ(a.predict_subgoal(kObs, kGoal), sub_before);
    EXPECT_EQ(a.save(), before);  // nothing moved: networks, optimizers, codebooks, counters
    EXPECT_EQ(a.update(random_batch(data, 16), ra).nonfinite, "");  // and it goes on
  }
}

TEST(RISAgent, LoadRejectsAnotherLearner) {
  TestRIS sac(spec2d(), tiny_learner("sac", true), 5);
  TestRIS ris(spec2d(), tiny_learner("ris", true), 5);
  try {
    ris.load(sac.save(), "ckpt/a");
    FAIL() << "loaded a sac archive into ris";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ckpt/a"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
  }
  LowLevelSettings other = tiny_learner("ris", true);
  other.ris.high_hidden = {8};
  TestRIS ris_other(spec2d(), other, 5);
  EXPECT_THROW(ris_other.load(ris.save(), "ckpt"), Error);
  EXPECT_THROW(ris.load("garbage", "ckpt"), Error);
  LowLevelSettings td3 = tiny_learner("td3", true);
  TestTD3 t(spec2d(), td3, 5);
  EXPECT_THROW(sac.load(t.save(), "ckpt"), Error);
  EXPECT_THROW(TestRIS(spec2d(), td3, 5), Error);  // RISAgent is only sac / ris
}

TEST(RISAgent, RisUpdateTrainsTheHighLevelPolicy) {
  pin_compute_threads();
  LowLevelSettings s = tiny_learner("ris", true);
  s.ris.high_lr = 1e-3;
  TestRIS a(spec2d(), s, 3);
  EXPECT_TRUE(a.wants_candidates());
  EXPECT_FALSE(TestRIS(spec2d(), tiny_learner("sac", true), 3).wants_candidates());
  Rng r(1), data(2);
  Batch no_cand = random_batch(data, 16);
  no_cand.cand_obs.clear();
  no_cand.cand_goal.clear();
  EXPECT_THROW(a.update(no_cand, r), Error);

  const Vec before = a.predict_subgoal(kObs, kGoal);
  for (int i = 0; i < 5; ++i) {
    UpdateStats st = a.update(random_batch(data, 16), r);
    ASSERT_EQ(st.nonfinite, "");
    EXPECT_TRUE(std::isfinite(st.critic_loss) && std::isfinite(st.actor_loss));
    const RISStats& rs = a.last_stats();
    EXPECT_TRUE(std::isfinite(rs.high_loss));
    EXPECT_NE(rs.high_loss, 0.0);
    EXPECT_TRUE(std::isfinite(rs.kl));
    EXPECT_TRUE(std::isfinite(rs.adv_mean));
    EXPECT_GT(rs.rep_commit, 0.0);
    EXPECT_EQ(rs.alpha, 0.1);
  }
  const Vec after = a.predict_subgoal(kObs, kGoal);
  ASSERT_EQ(after.size(), 2u);
  EXPECT_TRUE(after[0] != before[0] || after[1] != before[1]);
  // distances come from the critic and are steps-to-go, >= 0
  float obs[4] = {1, 2, 0, 0}, goal[2] = {3, -1}, d = -1;
  a.distance_batch(obs, goal, 1, &d);
  EXPECT_GE(d, 0.0f);
}

// A problem whose cheapest subgoals lie at the midpoint: with gamma = 0 and the dense reward
// -||s - g|| the critic learns V(x, y) = -||x - y||, so a candidate c costs
// max(||s - c||, ||c - g||), smallest halfway. pi_H, trained on random (state, goal) pairs with
// uniform candidates, must put its mean for a given pair near the pair's midpoint (the untrained
// mean is about the box's centre, 3.6 away). About 2 s.
TEST(RISAgent, HighLevelPolicyPredictsAMidpoint) {
  pin_compute_threads();
  EnvSpec spec;
  spec.name = "plane";
  spec.obs_dim = spec.goal_dim = spec.act_dim = 2;
  spec.obs_scale = {5, 5};
  spec.obs_offset = {0, 0};
  spec.goal_low = {-5, -5};
  spec.goal_high = {5, 5};
  spec.max_episode_steps = 50;
  spec.sparse_reward = false;
  LowLevelSettings s = tiny_learner("ris", false);
  s.actor_critic.hidden = {64, 64};
  s.actor_critic.gamma = 0;
  s.ris.high_lr = 3e-3;
  TestRIS a(spec, s, 7);
  Rng r(1), data(2);
  const double start[2] = {-4, 2}, goal[2] = {0, 4};
  const double mid[2] = {-2, 3};
  auto plane_batch = [&]() {
    const int n = 32;
    Batch b;
    b.n = n;
    for (int i = 0; i < n; ++i) {
      float o[2], g[2];
      for (int k = 0; k < 2; ++k) {
        o[k] = static_cast<float>(data.uniform(-5, 5));
        g[k] = static_cast<float>(data.uniform(-5, 5));
        b.obs.push_back(o[k]);
        b.next_obs.push_back(o[k]);
        b.goal.push_back(g[k]);
        b.action.push_back(static_cast<float>(data.uniform(-1, 1)));
        float c = static_cast<float>(data.uniform(-5, 5));
        b.cand_obs.push_back(c);
        b.cand_goal.push_back(c);
      }
      b.reward.push_back(-std::hypot(o[0] - g[0], o[1] - g[1]));
    }
    return b;
  };
  const Vec before = a.predict_subgoal(start, goal);
  for (int i = 0; i < 450; ++i) ASSERT_EQ(a.update(plane_batch(), r).nonfinite, "");
  // the critic knows distances
  const float o[2] = {-4, 2}, g[2] = {0, 4};
  float d = 0;
  a.distance_batch(o, g, 1, &d);  // dense: -V (1 - gamma) = the distance
  EXPECT_NEAR(d, std::hypot(4.0, 2.0), 0.5);
  const Vec sub = a.predict_subgoal(start, goal);
  const double err = std::hypot(sub[0] - mid[0], sub[1] - mid[1]);
  EXPECT_LT(err, 0.75) << "pi_H mean (" << sub[0] << ", " << sub[1] << ")";
  EXPECT_LT(err, std::hypot(before[0] - mid[0], before[1] - mid[1]));
}

// Learning sanity: a one-step problem (gamma = 0, reward -||s + a - g|| for goals within reach);
// both learners must learn to act towards the goal. About 2.5 s.
TEST(RISAgent, LearnsAOneStepReachingTask) {
  pin_compute_threads();
  EnvSpec spec;
  spec.name = "reach";
  spec.obs_dim = spec.goal_dim = spec.act_dim = 2;
  spec.obs_scale = {1, 1};
  spec.obs_offset = {0, 0};
  spec.goal_low = {-1, -1};
  spec.goal_high = {1, 1};
  spec.max_episode_steps = 1;
  spec.sparse_reward = false;
  for (const char* algo : {"sac", "ris"}) {
    SCOPED_TRACE(algo);
    LowLevelSettings s = tiny_learner(algo, false);
    s.actor_critic.hidden = {64, 64};
    s.actor_critic.gamma = 0;
    s.ris.sac_init_alpha = 0.05;
    s.ris.alpha = 0.01;
    TestRIS a(spec, s, 4);
    Rng r(1), data(2), test(3);
    auto error = [&]() {
      double total = 0;
      for (int i = 0; i < 50; ++i) {
        double o[2], act[2];
        Subgoal sg;
        sg.goal.resize(2);
        for (int k = 0; k < 2; ++k) {
          o[k] = test.uniform(-0.5, 0.5);
          sg.goal[k] = o[k] + test.uniform(-0.8, 0.8);
        }
        a.act(o, sg, act);
        total += std::hypot(o[0] + act[0] - sg.goal[0], o[1] + act[1] - sg.goal[1]);
      }
      return total / 50;
    };
    const double initial = error();
    for (int it = 0; it < 300; ++it) {
      const int n = 32;
      Batch b;
      b.n = n;
      for (int i = 0; i < n; ++i) {
        float o[2], g[2], ac[2];
        for (int k = 0; k < 2; ++k) {
          o[k] = static_cast<float>(data.uniform(-0.5, 0.5));
          g[k] = static_cast<float>(o[k] + data.uniform(-0.8, 0.8));
          ac[k] = static_cast<float>(data.uniform(-1, 1));
          b.obs.push_back(o[k]);
          b.next_obs.push_back(o[k] + ac[k]);
          b.goal.push_back(g[k]);
          b.action.push_back(ac[k]);
          float c = static_cast<float>(data.uniform(-1, 1));
          b.cand_obs.push_back(c);
          b.cand_goal.push_back(c);
        }
        b.reward.push_back(-std::hypot(o[0] + ac[0] - g[0], o[1] + ac[1] - g[1]));
      }
      ASSERT_EQ(a.update(b, r).nonfinite, "");
    }
    const double final_error = error();
    EXPECT_LT(final_error, 0.5 * initial) << "initial " << initial;
    EXPECT_LT(final_error, 0.25);
  }
}

// relative_goal (HRAC's no_xy) for SAC and RIS as for TD3: the actor and critics see the goal
// minus the achieved goal and not their own x, y, so moving the agent and its goal together
// leaves actions and values as they were; pi_H keeps the whole observation.
TEST(RISAgent, ARelativeGoalPolicyIsTheSameEverywhere) {
  pin_compute_threads();
  EnvSpec sp = spec2d();
  sp.achieved_in_obs = 0;
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.algo) + (c.bottleneck ? " bottleneck" : " flat"));
    LowLevelSettings st = tiny_learner(c.algo, c.bottleneck);
    st.relative_goal = true;
    TestRIS a(sp, st, 5), b(sp, st, 5);
    Rng r(1), data(2), rb(1), datab(2);
    for (int i = 0; i < 10; ++i) {
      UpdateStats u = a.update(random_batch(data, 16), r);
      ASSERT_EQ(u.nonfinite, "");
      EXPECT_TRUE(std::isfinite(u.critic_loss) && std::isfinite(u.actor_loss));
      EXPECT_EQ(u.critic_loss, b.update(random_batch(datab, 16), rb).critic_loss);  // seeded
    }
    const float obs[8] = {1.0f, -2.0f, 0.3f, -0.1f, 3.0f, 1.5f, 0.3f, -0.1f};  // same velocity
    const float goals[4] = {2.0f, -1.0f, 4.0f, 2.5f};  // the same offset (1, 1) from each
    float act[4], dist[2];
    a.act_batch(obs, goals, 2, act);
    a.distance_batch(obs, goals, 2, dist);
    if (!c.bottleneck) {
      // (with the bottleneck the two goals have their own codes, whose prototypes sit at other
      // offsets from the goals; the code test below covers that case)
      EXPECT_NEAR(act[0], act[2], 1e-5);
      EXPECT_NEAR(act[1], act[3], 1e-5);
      EXPECT_NEAR(dist[0], dist[1], 1e-3);
    }
    // one-row calls act as the batched rows
    for (int i = 0; i < 2; ++i) {
      double o[4], x[2];
      for (int k = 0; k < 4; ++k) o[k] = obs[i * 4 + k];
      Subgoal g;
      g.goal = {goals[i * 2], goals[i * 2 + 1]};
      a.act(o, g, x);
      EXPECT_NEAR(x[0], act[i * 2], 1e-5);
      EXPECT_NEAR(x[1], act[i * 2 + 1], 1e-5);
      if (c.bottleneck) {
        // a raw goal and its code tuple reach the policy the same way
        Subgoal code;
        code.is_code = true;
        const double gd[2] = {g.goal[0], g.goal[1]};
        code.code = a.encode(gd);
        code.goal = a.decode(code.code);
        double y[2];
        a.act(o, code, y);
        EXPECT_NEAR(x[0], y[0], 1e-5);
        EXPECT_NEAR(x[1], y[1], 1e-5);
      }
    }
    // a different offset from the same place is another input
    const float other[4] = {2.0f, -1.0f, -3.0f, 4.0f};
    float act2[4];
    a.act_batch(obs, other, 2, act2);
    EXPECT_TRUE(act2[0] != act2[2] || act2[1] != act2[3]);
    if (std::string(c.algo) == "ris") {
      // pi_H places subgoals where the agent is: its x, y change its prediction
      const double here[4] = {1, -2, 0.3, -0.1}, there[4] = {-3, 3, 0.3, -0.1}, g[2] = {2, 2};
      EXPECT_NE(a.predict_subgoal(here, g), a.predict_subgoal(there, g));
    }
  }
  // a flat relative policy has the shapes of a flat absolute one: loading one as the other fails
  {
    LowLevelSettings rel = tiny_learner("ris", false), abs_ = tiny_learner("ris", false);
    rel.relative_goal = true;
    TestRIS r(sp, rel, 1), a(sp, abs_, 1);
    EXPECT_THROW(a.load(r.save(), "rel.bin"), Error);
    EXPECT_THROW(r.load(a.save(), "abs.bin"), Error);
    EXPECT_NO_THROW(r.load(r.save(), "rel.bin"));
  }
  // an env whose observation does not hold its achieved goal cannot have it
  LowLevelSettings st = tiny_learner("ris", false);
  st.relative_goal = true;
  EnvSpec none = spec2d();
  none.achieved_in_obs = -1;
  EXPECT_THROW(TestRIS(none, st, 1), Error);
}

TEST(RISAgent, MakeLowLevelDispatches) {
  EXPECT_FALSE(make_learner(spec2d(), tiny_learner("sac", true), 1)->wants_candidates());
  auto ris = make_learner(spec2d(), tiny_learner("ris", true), 1);
  EXPECT_TRUE(ris->wants_candidates());
  EXPECT_NE(dynamic_cast<RISAgent*>(ris.low.get()), nullptr);
  EXPECT_NE(dynamic_cast<TD3Agent*>(make_learner(spec2d(), tiny_learner("td3", true), 1).low.get()),
            nullptr);
  EXPECT_THROW(make_learner(spec2d(), tiny_learner("ppo", true), 1), Error);
}

}  // namespace
}  // namespace dgrl
