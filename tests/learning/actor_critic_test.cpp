// ActorCritic and ActorCriticAgent::Parts: the twin critics and their targets, the guarded
// optimizer step, the TD target's clip, the shared update steps and the archive around a
// learner's own entries; and ActorCriticAgent's answers for TD3Agent and RISAgent alike.
#include "learning/actor_critic.h"

#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <string>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/ris_agent.h"
#include "learning/td3_agent.h"
#include "test_util.h"
#include "toy_batch.h"

namespace dgrl {
namespace {

ActorCritic small(uint64_t seed) {
  torch::manual_seed(seed);
  ActorCritic ac;
  ac.actor = make_mlp(3, {8}, 2);
  ac.actor_t = make_mlp(3, {8}, 2);
  ac.make_critics(5, {8});
  hard_update(*ac.actor_t, *ac.actor);
  ac.make_optimizers(1e-3, 1e-3, 0.0);
  return ac;
}

TEST(ActorCritic, CriticsStartEqualToTheirTargetsAndMoveByPolyakSteps) {
  ActorCritic a = small(1), b = small(1);
  EXPECT_TRUE(same_parameters(*a.q1, *a.q1_t) && same_parameters(*a.q2, *a.q2_t) &&
              same_parameters(*a.actor, *a.actor_t));
  EXPECT_FALSE(same_parameters(*a.q1, *a.q2));
  EXPECT_TRUE(same_parameters(*a.q1, *b.q1) &&
              same_parameters(*a.actor, *b.actor));  // one seed, one draw order
  auto in = torch::rand({4, 5});
  EXPECT_TRUE(torch::equal(a.min_q(in), torch::min(a.q1->forward(in), a.q2->forward(in))));
  EXPECT_TRUE(torch::equal(a.min_q_target(in), a.min_q(in)));
  std::string nonfinite;
  ASSERT_TRUE(guarded_step(*a.critic_opt, a.regress(in, torch::zeros({4, 1}), false).loss, "critic",
                           &nonfinite));
  EXPECT_FALSE(same_parameters(*a.q1, *a.q1_t));
  auto before = a.q1_t->parameters()[0].clone();
  a.soft_update_critics(1.0);  // tau 1: the target becomes the network
  EXPECT_TRUE(same_parameters(*a.q1, *a.q1_t) && same_parameters(*a.q2, *a.q2_t));
  EXPECT_FALSE(torch::equal(before, a.q1_t->parameters()[0]));
}

TEST(ActorCritic, RegressionIsMSEOrSmoothL1OverBothCritics) {
  ActorCritic a = small(2);
  auto in = torch::rand({6, 5}), y = torch::full({6, 1}, -3.0);
  auto c1 = a.q1->forward(in), c2 = a.q2->forward(in);
  auto mse = a.regress(in, y, false), huber = a.regress(in, y, true);
  EXPECT_TRUE(torch::equal(mse.q1, c1));
  EXPECT_TRUE(torch::allclose(mse.loss, torch::mse_loss(c1, y) + torch::mse_loss(c2, y)));
  EXPECT_TRUE(
      torch::allclose(huber.loss, torch::smooth_l1_loss(c1, y) + torch::smooth_l1_loss(c2, y)));
  EXPECT_LT(huber.loss.item<double>(), mse.loss.item<double>());  // errors of about 3
}

TEST(ActorCritic, AGuardedStepSkipsANonFiniteLossOrGradient) {
  ActorCritic a = small(3);
  auto before = a.actor->parameters()[0].clone();
  std::string what;
  auto in = torch::rand({4, 3});
  auto nan_loss = a.actor->forward(in).sum() * std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(guarded_step(*a.actor_opt, nan_loss, "manager actor", &what));
  EXPECT_EQ(what, "manager actor loss");
  EXPECT_TRUE(torch::equal(before, a.actor->parameters()[0]));
  // a finite loss (0) with an infinite gradient: d sqrt(u) / du at u = 0
  auto w = a.actor->parameters()[0];
  auto steep = torch::sqrt(w - w.detach()).sum();
  what.clear();
  EXPECT_FALSE(guarded_step(*a.actor_opt, steep, "actor", &what));
  EXPECT_EQ(what, "actor gradient");
  EXPECT_TRUE(torch::equal(before, a.actor->parameters()[0]));
  what.clear();
  EXPECT_TRUE(guarded_step(*a.actor_opt, a.actor->forward(in).pow(2).mean(), "actor", &what));
  EXPECT_EQ(what, "");
  EXPECT_FALSE(torch::equal(before, a.actor->parameters()[0]));
}

TEST(ActorCritic, TheTDTargetIsClippedUnderSparseRewardsWhenAsked) {
  ActorCriticSettings t;
  t.gamma = 0.5;  // values in [-2, 0]
  auto r = torch::tensor({{-1.0f}, {0.0f}}), v = torch::tensor({{-10.0f}, {4.0f}});
  EXPECT_TRUE(torch::allclose(td_target(r, v, t, true), torch::tensor({{-2.0f}, {0.0f}})));
  EXPECT_TRUE(torch::allclose(td_target(r, v, t, false), torch::tensor({{-6.0f}, {2.0f}})));
  t.clip_target = false;
  EXPECT_TRUE(torch::allclose(td_target(r, v, t, true), torch::tensor({{-6.0f}, {2.0f}})));
}

LowLevelSettings tiny(const std::string& algo) {
  LowLevelSettings s;
  s.algo = parse_enum(low_level_algos(), "low.algo", algo);
  s.actor_critic.hidden = {16};
  s.vq.hidden = {16};
  s.vq.codes = 8;
  s.ris.high_hidden = {16};
  s.ris.n_ensemble = 2;
  return s;
}

// The parts alone over a quantizer of their own, with a TD3-shaped actor-critic, as a learner
// builds them
struct Learner : OwnQuantizer, ActorCriticAgent::Parts {
  explicit Learner(uint64_t seed)
      : OwnQuantizer(toy_spec2d(), tiny("td3"), seed),
        Parts(toy_spec2d(), tiny("td3"), *quantizer) {
    const int in = od + goals->feature_dim();
    ac.actor = make_mlp(in, s.actor_critic.hidden, ad);
    ac.actor_t = make_mlp(in, s.actor_critic.hidden, ad);
    ac.make_critics(in + ad, s.actor_critic.hidden);
    hard_update(*ac.actor_t, *ac.actor);
    ac.make_optimizers(1e-3, 1e-3, 0.0);
  }
};

TEST(ActorCriticParts, TheCriticStepCountsOnlyAnUpdateItApplied) {
  std::string nonfinite;
  Learner m(1);
  Rng rng(2), data(3);
  Batch b = toy_batch(data, 8);
  auto gn = m.goals->norm_goal(to_tensor(b.goal, 8, 2));
  GoalFeatures::Pass p;
  ASSERT_TRUE(m.goals->begin_pass(gn, rng, &p, &nonfinite));
  auto o = to_tensor(b.obs, 8, 4);
  auto f = m.goals->batch_features(gn, p, o, o);
  auto in = torch::cat({m.goals->view_obs(o), f.at, to_tensor(b.action, 8, 2)}, 1);
  UpdateStats st;
  auto bad = m.ac.regress(in, torch::full({8, 1}, std::numeric_limits<float>::infinity()), false);
  EXPECT_FALSE(m.step_critic(bad.loss, p, &st));
  EXPECT_EQ(st.nonfinite, "critic loss");
  EXPECT_EQ(m.updates, 0);
  st = UpdateStats();
  auto good = m.ac.regress(in, torch::zeros({8, 1}), false);
  ASSERT_TRUE(m.step_critic(good.loss, p, &st));
  EXPECT_EQ(m.updates, 1);
  m.finish(good.loss, good.q1, p, rng, &st);
  EXPECT_EQ(st.critic_loss, good.loss.item<double>());
  EXPECT_EQ(st.vq_recon, p.ae.recon.item<double>());
}

// a learner with a tag and an entry of its own, as RISAgent's
struct Tagged : Learner {
  explicit Tagged(uint64_t seed) : Learner(seed) {}
  int64_t own = 0;
  void save_tag(torch::serialize::OutputArchive& ar) const override {
    ar.write("who", torch::tensor(int64_t{7}));
  }
  void check_tag(torch::serialize::InputArchive& ar, const std::string& source) override {
    torch::Tensor t;
    ar.read("who", t);
    if (t.item<int64_t>() != 7) throw Error(source + ": another learner");
  }
  void save_own(torch::serialize::OutputArchive& ar, bool policy_only) const override {
    if (!policy_only) ar.write("own", torch::tensor(own));
  }
  void load_own(torch::serialize::InputArchive& ar, bool policy_only) override {
    if (policy_only) return;
    torch::Tensor t;
    ar.read("own", t);
    own = t.item<int64_t>();
  }
};

std::string bytes_of(const ActorCriticAgent::Parts& p, bool policy_only) {
  torch::serialize::OutputArchive ar;
  p.save(ar, policy_only);
  return archive_bytes(ar);
}

void load_into(ActorCriticAgent::Parts& p, const std::string& bytes) {
  read_archive(bytes, "ckpt", "learner state",
               [&](torch::serialize::InputArchive& ar) { p.load(ar, "ckpt"); });
}

TEST(ActorCriticParts, TheArchiveFramesALearnersOwnEntries) {
  Tagged a(1), b(2), c(3);
  a.updates = 17;
  a.last_actor_loss = -2.5;
  a.own = 42;
  load_into(b, bytes_of(a, false));
  EXPECT_EQ(b.own, 42);
  EXPECT_TRUE(same_parameters(*b.ac.q1_t, *a.ac.q1_t) &&
              same_parameters(*b.goals->ae.encoder, *a.goals->ae.encoder));
  const std::string policy = bytes_of(a, true);
  EXPECT_LT(policy.size(), bytes_of(a, false).size());  // no targets or optimizer moments
  load_into(c, policy);
  EXPECT_EQ(c.own, 0);
  EXPECT_TRUE(same_parameters(*c.ac.actor, *a.ac.actor) && same_parameters(*c.ac.q1_t, *c.ac.q1));
  for (const Tagged* t : {&b, &c}) {
    EXPECT_EQ(t->updates, 17);
    EXPECT_EQ(t->last_actor_loss, -2.5);
  }
  // the tag is read first: an archive without it is of another learner
  Learner plain(4);
  Tagged d(5);
  EXPECT_EQ(error_of([&] { load_into(d, bytes_of(plain, false)); }).rfind("ckpt: ", 0), 0u);
}

TEST(ActorCriticAgent, AnswersForEveryLearnerFromItsParts) {
  const EnvSpec sp = toy_spec2d();
  for (const char* algo : {"td3", "sac", "ris"}) {
    SCOPED_TRACE(algo);
    OwnedLearner a = make_learner(sp, tiny(algo), 4);
    ASSERT_NE(dynamic_cast<ActorCriticAgent*>(a.low.get()), nullptr);
    EXPECT_STREQ(enum_name(low_level_algos(), a->settings().algo), algo);
    Rng rng(1), data(2);
    for (int i = 0; i < 3; ++i) EXPECT_EQ(a->update(toy_batch(data, 16, true), rng).nonfinite, "");
    EXPECT_EQ(a->updates(), 3);
    const double g[2] = {2, -1};
    const CodeTuple code = a.quantizer->encode(g);
    EXPECT_EQ(code.size(), 2u);
    // the two archives load into a learner of another seed, which then acts as this one, and
    // its quantizer codes as this one's
    for (const std::string& bytes : {a->save(), a->save_policy()}) {
      auto b = make_learner(sp, tiny(algo), 9);
      b->load(bytes, "ckpt");
      EXPECT_EQ(b->updates(), 3);
      EXPECT_EQ(b.quantizer->encode(g), code);
      double obs[4] = {1, 2, 0, 0}, x[2], y[2];
      Subgoal sg;
      sg.goal = {g[0], g[1]};
      a->act(obs, sg, x);
      b->act(obs, sg, y);
      EXPECT_EQ(x[0], y[0]);
      EXPECT_EQ(x[1], y[1]);
    }
  }
}

}  // namespace
}  // namespace dgrl
