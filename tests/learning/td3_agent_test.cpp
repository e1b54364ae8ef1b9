// TD3Agent: seeded construction, exact save/load of the whole learner, and codes/prototypes.
#include "learning/td3_agent.h"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <memory>
#include <string>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/threads.h"
#include "test_util.h"
#include "toy_batch.h"

namespace dgrl {
namespace {

EnvSpec spec2d() { return toy_spec2d(); }

TEST(TD3Agent, SameSeedSameUpdates) {
  pin_compute_threads();
  for (bool bottleneck : {true, false}) {
    TestTD3 a(spec2d(), tiny_learner("td3", bottleneck), 11),
        b(spec2d(), tiny_learner("td3", bottleneck), 11);
    Rng ra(1), rb(1), data(2);
    for (int i = 0; i < 5; ++i) {
      Batch batch = toy_batch(data, 16);
      UpdateStats x = a.update(batch, ra), y = b.update(batch, rb);
      EXPECT_EQ(x.critic_loss, y.critic_loss);
      EXPECT_EQ(x.vq_recon, y.vq_recon);
    }
  }
}

TEST(TD3Agent, SaveLoadContinuesBitForBit) {
  pin_compute_threads();
  TestTD3 a(spec2d(), tiny_learner("td3", true), 5);
  Rng ra(1), data(2);
  for (int i = 0; i < 7; ++i) a.update(toy_batch(data, 16), ra);
  std::string img = a.save();
  TestTD3 b(spec2d(), tiny_learner("td3", true), 999);  // other init, overwritten by load
  b.load(img, "test");
  EXPECT_EQ(b.updates(), a.updates());
  Rng rb = ra;
  for (int i = 0; i < 4; ++i) {
    Batch batch = toy_batch(data, 16);
    UpdateStats x = a.update(batch, ra), y = b.update(batch, rb);
    EXPECT_EQ(x.critic_loss, y.critic_loss);
    EXPECT_EQ(x.actor_loss, y.actor_loss);
    EXPECT_EQ(x.vq_commit, y.vq_commit);
  }
  double obs[4] = {1, 2, 0, 0}, act_a[2], act_b[2];
  Subgoal sg;
  sg.goal = {3, -1};
  a.act(obs, sg, act_a);
  b.act(obs, sg, act_b);
  EXPECT_EQ(act_a[0], act_b[0]);
  EXPECT_EQ(act_a[1], act_b[1]);
}

TEST(TD3Agent, APolicyOnlyImageActsAndMeasuresAsTheLearner) {
  pin_compute_threads();
  TestTD3 a(spec2d(), tiny_learner("td3", true), 5);
  Rng ra(1), data(2);
  for (int i = 0; i < 7; ++i) a.update(toy_batch(data, 16), ra);
  const std::string full = a.save(), policy = a.save_policy();
  EXPECT_LT(policy.size(), full.size() / 2);  // no targets, no Adam moments
  TestTD3 b(spec2d(), tiny_learner("td3", true), 999);
  b.load(policy, "model");
  EXPECT_EQ(b.updates(), a.updates());
  double obs[4] = {1, 2, 0, 0}, act_a[2], act_b[2];
  Subgoal sg;
  sg.goal = {3, -1};
  a.act(obs, sg, act_a);
  b.act(obs, sg, act_b);
  EXPECT_EQ(act_a[0], act_b[0]);
  EXPECT_EQ(act_a[1], act_b[1]);
  const float fo[4] = {1, 2, 0, 0}, fg[2] = {3, -1};
  float da = 0, db = 0;
  a.distance_batch(fo, fg, 1, &da);
  b.distance_batch(fo, fg, 1, &db);
  EXPECT_EQ(da, db);
  const double g[2] = {3, -1};
  EXPECT_EQ(a.encode(g), b.encode(g));
  // and it goes on learning from there (fresh optimizers), as a loaded learner must
  Rng rb(3);
  EXPECT_TRUE(b.update(toy_batch(data, 16), rb).nonfinite.empty());
}

TEST(TD3Agent, NonFiniteUpdatesAreReportedAndNotApplied) {
  pin_compute_threads();
  TestTD3 a(spec2d(), tiny_learner("td3", true), 5);
  Rng ra(1), data(2);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.update(toy_batch(data, 16), ra).nonfinite, "");
  const long long updates = a.updates();
  double obs[4] = {1, 2, 0, 0}, before[2], after[2];
  Subgoal sg;
  sg.goal = {3, -1};
  a.act(obs, sg, before);

  Batch nan_input = toy_batch(data, 16);
  nan_input.reward[3] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(a.update(nan_input, ra).nonfinite.find("batch input"), std::string::npos);
  // finite inputs whose activations overflow float: the loss is caught before any step
  Batch huge = toy_batch(data, 16);
  for (auto& v : huge.obs) v = 1e30f;
  std::string what = a.update(huge, ra).nonfinite;
  EXPECT_TRUE(what == "critic loss" || what == "critic gradient") << what;

  EXPECT_EQ(a.updates(), updates);
  a.act(obs, sg, after);
  EXPECT_EQ(before[0], after[0]);
  EXPECT_EQ(before[1], after[1]);
  EXPECT_EQ(a.update(toy_batch(data, 16), ra).nonfinite, "");  // and it goes on
}

TEST(TD3Agent, LoadRejectsAnotherArchitecture) {
  TestTD3 a(spec2d(), tiny_learner("td3", true), 5);
  LowLevelSettings other = tiny_learner("td3", true);
  other.actor_critic.hidden = {64};
  TestTD3 b(spec2d(), other, 5);
  EXPECT_THROW(b.load(a.save(), "ckpt"), Error);
  EXPECT_THROW(b.load("garbage", "ckpt"), Error);
}

TEST(TD3Agent, CodesAreStableAndPrototypesDecode) {
  pin_compute_threads();
  TestTD3 a(spec2d(), tiny_learner("td3", true), 3);
  Rng r(1), data(2);
  for (int i = 0; i < 30; ++i) a.update(toy_batch(data, 16), r);
  double g[2] = {1.5, -2.0};
  CodeTuple c = a.encode(g);
  ASSERT_EQ(c.size(), 2u);
  for (int v : c) {
    EXPECT_GE(v, 0);
    EXPECT_LT(v, 8);
  }
  std::vector<CodeTuple> batch;
  double gs[4] = {1.5, -2.0, 1.5, -2.0};
  a.encode_batch(gs, 2, &batch);
  EXPECT_EQ(batch[0], c);
  EXPECT_EQ(batch[1], c);
  Vec proto = a.decode(c);
  ASSERT_EQ(proto.size(), 2u);
  EXPECT_TRUE(std::isfinite(proto[0]) && std::isfinite(proto[1]));
  // actions are in range for a code subgoal and a goal subgoal
  double obs[4] = {0, 0, 0, 0}, act[2];
  Subgoal sg;
  sg.is_code = true;
  sg.code = c;
  sg.goal = proto;
  a.act(obs, sg, act);
  EXPECT_LE(std::abs(act[0]), 1.0);
  EXPECT_LE(std::abs(act[1]), 1.0);
}

// relative_goal (HRAC's no_xy): the policy sees goal - achieved goal and not its own position, so
// moving the agent and its goal together leaves every action and value as it was.
TEST(TD3Agent, ARelativeGoalPolicyIsTheSameEverywhere) {
  pin_compute_threads();
  EnvSpec sp = spec2d();
  sp.achieved_in_obs = 0;
  LowLevelSettings st = tiny_learner("td3", false);
  st.relative_goal = true;
  TestTD3 a(sp, st, 5);
  Rng r(1), data(2);
  for (int i = 0; i < 20; ++i) a.update(toy_batch(data, 16), r);
  const float obs[8] = {1.0f, -2.0f, 0.3f, -0.1f, 3.0f, 1.5f, 0.3f, -0.1f};  // same velocity
  const float goals[4] = {2.0f, -1.0f, 4.0f, 2.5f};  // the same offset (1, 1) from each
  float act[4], dist[2];
  a.act_batch(obs, goals, 2, act);
  a.distance_batch(obs, goals, 2, dist);
  EXPECT_FLOAT_EQ(act[0], act[2]);
  EXPECT_FLOAT_EQ(act[1], act[3]);
  EXPECT_FLOAT_EQ(dist[0], dist[1]);
  // ... while a different offset from the same place is another input
  const float other[4] = {2.0f, -1.0f, 1.0f, -3.0f};
  float act2[4];
  a.act_batch(obs, other, 2, act2);
  EXPECT_NE(act2[0], act2[2]);

  // with the bottleneck a goal still reaches the policy only through its code: a raw goal and
  // its code tuple as the subgoal give the same action
  LowLevelSettings sb = tiny_learner("td3", true);
  sb.relative_goal = true;
  TestTD3 b(sp, sb, 5);
  for (int i = 0; i < 20; ++i) b.update(toy_batch(data, 16), r);
  const double o[4] = {1.0, -2.0, 0.3, -0.1}, g[2] = {2.0, -1.0};
  Subgoal raw, code;
  raw.goal = {g[0], g[1]};
  code.is_code = true;
  code.code = b.encode(g);
  code.goal = b.decode(code.code);
  double x[2], y[2];
  b.act(o, raw, x);
  b.act(o, code, y);
  EXPECT_NEAR(x[0], y[0], 1e-6);  // the straight-through z_q may differ from the codeword by an ulp
  EXPECT_NEAR(x[1], y[1], 1e-6);
}

// An agent with the achieved goal at obs[0:2], after ten updates on random batches from data.
std::unique_ptr<TestTD3> trained(bool bottleneck, bool relative, uint64_t seed, Rng& data) {
  EnvSpec sp = spec2d();
  sp.achieved_in_obs = 0;
  LowLevelSettings st = tiny_learner("td3", bottleneck);
  st.relative_goal = relative;
  auto a = std::make_unique<TestTD3>(sp, st, seed);
  Rng r(1);
  for (int i = 0; i < 10; ++i) a->update(toy_batch(data, 16), r);
  return a;
}

// Each listed row of one act_batch call over obs/goals gets the action a one-row call gives it.
void expect_rows_act_alone(const TD3Agent& a, const std::vector<float>& obs,
                           const std::vector<float>& goals, const std::vector<int>& rows,
                           const std::string& what) {
  const int n = static_cast<int>(goals.size() / 2);
  std::vector<float> act(static_cast<size_t>(n) * 2);
  a.act_batch(obs.data(), goals.data(), n, act.data());
  for (int i : rows) {
    float one[2];
    a.act_batch(&obs[static_cast<size_t>(i) * 4], &goals[static_cast<size_t>(i) * 2], 1, one);
    EXPECT_NEAR(act[static_cast<size_t>(i) * 2], one[0], 1e-5) << "row " << i << what;
    EXPECT_NEAR(act[static_cast<size_t>(i) * 2 + 1], one[1], 1e-5) << "row " << i << what;
  }
}

// act_batch works through big batches (HRAC's correction asks for ~15k rows) in chunks; every row
// still gets the action a one-row call gives it, across the chunk boundaries.
TEST(TD3Agent, BatchedActionsMatchSingleActionsAcrossChunks) {
  pin_compute_threads();
  Rng data(3);
  auto a = trained(true, true, 7, data);
  const int n = 2500;  // more than two chunks, the last one partial
  std::vector<float> obs(static_cast<size_t>(n) * 4), goals(static_cast<size_t>(n) * 2);
  for (auto& v : obs) v = static_cast<float>(data.uniform(-2, 2));
  for (auto& v : goals) v = static_cast<float>(data.uniform(-2, 2));
  expect_rows_act_alone(*a, obs, goals, {0, 1023, 1024, 2047, 2048, n - 1}, "");
}

// Rows that repeat a goal (HRAC's correction: each candidate subgoal over k steps) share its
// encoding; each row still gets the action it gets alone, for every goal input the policy has.
TEST(TD3Agent, RowsRepeatingAGoalKeepTheActionsTheyGetAlone) {
  pin_compute_threads();
  for (bool bottleneck : {true, false})
    for (bool relative : {true, false}) {
      Rng data(4);
      auto a = trained(bottleneck, relative, 11, data);
      const int k = 7, runs = 400, n = k * runs;  // runs cross the chunk boundaries
      std::vector<float> obs(static_cast<size_t>(n) * 4), goals(static_cast<size_t>(n) * 2);
      for (auto& v : obs) v = static_cast<float>(data.uniform(-2, 2));
      for (int run = 0; run < runs; ++run) {
        const float g0 = static_cast<float>(data.uniform(-2, 2));
        const float g1 = static_cast<float>(data.uniform(-2, 2));
        for (int t = 0; t < k; ++t) {
          goals[static_cast<size_t>(run * k + t) * 2] = g0;
          goals[static_cast<size_t>(run * k + t) * 2 + 1] = run % 5 == 4 && t == 3 ? -g1 : g1;
        }
      }
      std::vector<int> rows;
      for (int i = 0; i < n; i += 13) rows.push_back(i);
      expect_rows_act_alone(
          *a, obs, goals, rows,
          " bottleneck " + std::to_string(bottleneck) + " relative " + std::to_string(relative));
    }
}

// act() runs one row through plain loops; it gives act_batch's action for every goal input, for
// raw goals and for code tuples (whose codewords stand for the goal), and refuses a bad code.
TEST(TD3Agent, OneRowActionIsTheBatchedOne) {
  pin_compute_threads();
  for (bool bottleneck : {true, false})
    for (bool relative : {true, false}) {
      Rng data(6);
      auto agent = trained(bottleneck, relative, 13, data);
      const TestTD3& a = *agent;
      const VQSettings& vq = a.settings().vq;
      for (int trial = 0; trial < 40; ++trial) {
        double obs[4];
        for (double& v : obs) v = data.uniform(-2, 2);
        Subgoal sg;
        sg.goal.resize(2);
        for (double& v : sg.goal) v = data.uniform(-2, 2);
        if (bottleneck && trial % 2) {
          sg.is_code = true;
          sg.code = a.encode(sg.goal.data());
          sg.goal = a.decode(sg.code);
        }
        double one[2];
        a.act(obs, sg, one);
        // the batched pass of the same goal: a raw goal as is; a code through its own raw goal,
        // which the bottleneck quantizes to the same code
        const float fo[4] = {float(obs[0]), float(obs[1]), float(obs[2]), float(obs[3])};
        const float fg[2] = {float(sg.goal[0]), float(sg.goal[1])};
        float batched[2];
        a.act_batch(fo, fg, 1, batched);
        if (sg.is_code && a.encode(sg.goal.data()) != sg.code)
          continue;  // a prototype off its cell
        EXPECT_NEAR(one[0], batched[0], 1e-5) << bottleneck << relative << " trial " << trial;
        EXPECT_NEAR(one[1], batched[1], 1e-5) << bottleneck << relative << " trial " << trial;
      }
      if (bottleneck) {
        Subgoal bad;
        bad.is_code = true;
        bad.code = CodeTuple(vq.groups, vq.codes);  // one past the last code
        bad.goal = Vec(2, 0.0);
        double out[2];
        EXPECT_THROW(a.act(std::array<double, 4>{0, 0, 0, 0}.data(), bad, out), Error);
      }
    }
}

TEST(TD3Agent, ARelativeGoalNeedsTheAchievedGoalInTheObservation) {
  LowLevelSettings st = tiny_learner("td3", true);
  st.relative_goal = true;
  try {
    make_learner(spec2d(), st, 1);  // spec2d() does not declare achieved_in_obs
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("low.relative_goal"), std::string::npos) << e.what();
  }
  // a flat relative policy has the shapes of a flat absolute one: loading one as the other fails
  {
    EnvSpec sp = spec2d();
    sp.achieved_in_obs = 0;
    LowLevelSettings rel = tiny_learner("td3", false), abs_ = tiny_learner("td3", false);
    rel.relative_goal = true;
    TestTD3 r(sp, rel, 1), a(sp, abs_, 1);
    try {
      a.load(r.save(), "rel.bin");
      FAIL() << "expected an error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("low.relative_goal=true"), std::string::npos)
          << e.what();
    }
    EXPECT_NO_THROW(r.load(r.save(), "rel.bin"));
  }
  // ... and so do SAC and RIS (tests/learning/ris_agent_test.cpp), which have it too
  for (const char* algo : {"sac", "ris"}) {
    st.algo = parse_enum(low_level_algos(), "low.algo", algo);
    EXPECT_THROW(make_learner(spec2d(), st, 1), Error);
    EnvSpec sp = spec2d();
    sp.achieved_in_obs = 0;
    EXPECT_NO_THROW(make_learner(sp, st, 1));
  }
}

TEST(TD3Agent, LoadOfAnotherConfigIsOneErrorLine) {
  TestTD3 a(spec2d(), tiny_learner("td3", true), 5);
  LowLevelSettings wide = tiny_learner("td3", true);
  wide.actor_critic.hidden = {64, 64};
  // a policy-only archive reaches no optimizer moment, whose shapes would have told
  for (const std::string& bytes : {a.save(), a.save_policy()}) {
    TestTD3 b(spec2d(), wide, 5);  // a failed load leaves a learner half-read
    EXPECT_EQ(error_of([&] { b.load(bytes, "run/ckpt_7.bin"); }),
              "run/ckpt_7.bin: learner state does not match this config ('actor.0.weight' has "
              "shape [32, 12] in the archive, [64, 12] in this config)");
  }
}

}  // namespace
}  // namespace dgrl
