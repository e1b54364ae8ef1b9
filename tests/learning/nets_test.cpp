// nets: one row through an MLP without libtorch's ops gives the network's own output; learner
// archives round-trip, and one of another config is one error line naming its source.
#include "learning/nets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/adam.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

TEST(MlpRow, GivesTheNetworksOutputForOneRow) {
  pin_compute_threads();
  torch::manual_seed(3);
  // widths around the eight-lane blocks: 1, 7, 8, 9, 300 (HRAC's), and a net with no hidden layer
  for (const auto& [in, hidden, out] : std::vector<std::tuple<int, std::vector<int>, int>>{
           {2, {64, 64}, 8}, {32, {300, 300}, 8}, {9, {7}, 1}, {8, {}, 3}, {1, {9, 8}, 2}}) {
    auto net = make_mlp(in, hidden, out);
    for (int trial = 0; trial < 5; ++trial) {
      auto x = torch::randn({1, in});
      auto want = net->forward(x).contiguous();
      std::vector<float> got;
      mlp_row(net, x.data_ptr<float>(), &got);
      ASSERT_EQ(got.size(), static_cast<size_t>(out));
      for (int k = 0; k < out; ++k)
        EXPECT_NEAR(got[k], want.data_ptr<float>()[k], 1e-5 * (1 + std::abs(got[k])))
            << "in " << in << " out " << out << " unit " << k;
    }
  }
}

// a non-finite input comes out non-finite (the trainer's guards look for it), not clipped to 0
TEST(MlpRow, PassesANaNOn) {
  auto net = make_mlp(2, {4}, 1);
  const float x[2] = {std::numeric_limits<float>::quiet_NaN(), 1};
  std::vector<float> out;
  mlp_row(net, x, &out);
  EXPECT_TRUE(std::isnan(out.at(0)));
}

TEST(MlpRow, RefusesALayerItDoesNotKnow) {
  torch::nn::Sequential net(torch::nn::Linear(2, 3), torch::nn::Tanh());
  const float x[2] = {1, 2};
  std::vector<float> out;
  EXPECT_THROW(mlp_row(net, x, &out), c10::Error);
}

// The members save_actor_critic reads, as the learners name them.
struct Parts {
  torch::nn::Sequential actor, q1, q2, actor_t, q1_t, q2_t;
  std::unique_ptr<FusedAdam> actor_opt, critic_opt;
  explicit Parts(int hidden)
      : actor(make_mlp(3, {hidden}, 2)),
        q1(make_mlp(5, {hidden}, 1)),
        q2(make_mlp(5, {hidden}, 1)),
        actor_t(make_mlp(3, {hidden}, 2)),
        q1_t(make_mlp(5, {hidden}, 1)),
        q2_t(make_mlp(5, {hidden}, 1)) {
    actor_opt = std::make_unique<FusedAdam>(actor->parameters(), AdamSettings{});
    auto qp = q1->parameters();
    for (auto& p : q2->parameters()) qp.push_back(p);
    critic_opt = std::make_unique<FusedAdam>(qp, AdamSettings{});
  }
};

std::string archive_of(const Parts& p, bool policy_only) {
  torch::serialize::OutputArchive ar;
  save_actor_critic(ar, p, policy_only);
  return archive_bytes(ar);
}

TEST(ActorCriticArchive, AFullArchiveKeepsTheTargetsAndAPolicyOnlyOneResetsThem) {
  torch::manual_seed(1);
  Parts a(8), b(8);
  ASSERT_FALSE(same_parameters(*a.q1, *a.q1_t));  // drawn apart, as targets are after training
  auto load = [](Parts& into, const std::string& bytes, bool policy_only) {
    read_archive(bytes, "ckpt", "learner state", [&](torch::serialize::InputArchive& ar) {
      load_actor_critic(ar, into, policy_only);
    });
  };
  load(b, archive_of(a, false), false);
  EXPECT_TRUE(same_parameters(*b.actor, *a.actor) && same_parameters(*b.q2, *a.q2));
  EXPECT_TRUE(same_parameters(*b.q1_t, *a.q1_t) && same_parameters(*b.actor_t, *a.actor_t));
  Parts c(8);
  const std::string policy = archive_of(a, true);
  EXPECT_LT(policy.size(), archive_of(a, false).size());  // no targets or moments
  load(c, policy, true);
  EXPECT_TRUE(same_parameters(*c.q1, *a.q1));
  EXPECT_TRUE(same_parameters(*c.q1_t, *c.q1) && same_parameters(*c.q2_t, *c.q2) &&
              same_parameters(*c.actor_t, *c.actor));
}

TEST(ActorCriticArchive, AnArchiveOfAnotherConfigIsOneErrorLineNamingItsSource) {
  const std::string bytes = archive_of(Parts(8), false);
  for (const std::string& input : {bytes, std::string("not an archive")}) {
    Parts wide(16);  // a failed load leaves it half-read
    const std::string what = error_of([&] {
      read_archive(input, "run/checkpoints/ckpt_10.bin", "learner state",
                   [&](torch::serialize::InputArchive& ar) { load_actor_critic(ar, wide, false); });
    });
    EXPECT_EQ(
        what.rfind("run/checkpoints/ckpt_10.bin: learner state does not match this config (", 0),
        0u)
        << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  // an Error of the reader's own passes as it is
  EXPECT_EQ(error_of([&] {
              read_archive(bytes, "ckpt", "learner state", [](torch::serialize::InputArchive&) {
                throw Error("ckpt: is for low.algo=sac");
              });
            }),
            "ckpt: is for low.algo=sac");
}

}  // namespace
}  // namespace dgrl
