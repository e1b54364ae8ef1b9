// FusedAdam against torch::optim::Adam, its checkpoints (its own and torch's), its finiteness
// check; FrozenParams and soft_update from nets.h, which the learners' updates rely on with it.
#include "learning/adam.h"

#include <gtest/gtest.h>

#include <limits>
#include <sstream>

#include "learning/nets.h"

namespace dgrl {
namespace {

// A loss on a fresh random batch: the same gradients for two copies of one network.
torch::Tensor loss_of(torch::nn::Sequential& net, int step) {
  torch::manual_seed(100 + step);
  auto x = torch::randn({16, 5});
  auto y = torch::randn({16, 3});
  return torch::mse_loss(net->forward(x), y);
}

torch::nn::Sequential twin_of(torch::nn::Sequential& net) {
  auto copy = make_mlp(5, {12, 12}, 3);
  hard_update(*copy, *net);
  return copy;
}

double max_diff(torch::nn::Module& a, torch::nn::Module& b) {
  double d = 0;
  auto pa = a.parameters(), pb = b.parameters();
  for (size_t i = 0; i < pa.size(); ++i)
    d = std::max(d, (pa[i] - pb[i]).abs().max().item<double>());
  return d;
}

// An optimizer's archive written out and read back, as a checkpoint carries it.
template <typename Opt>
void roundtrip(const Opt& from, FusedAdam& to) {
  torch::serialize::OutputArchive out;
  from.save(out);
  std::ostringstream os;
  out.save_to(os);
  torch::serialize::InputArchive in;
  std::istringstream is(os.str());
  in.load_from(is);
  to.load(in);
}

void check_matches_torch(double weight_decay) {
  torch::manual_seed(0);
  auto ref = make_mlp(5, {12, 12}, 3);
  auto ours = twin_of(ref);
  auto start = twin_of(ref);
  torch::optim::Adam torch_adam(ref->parameters(),
                                torch::optim::AdamOptions(3e-3).weight_decay(weight_decay));
  FusedAdam fused(ours->parameters(), adam_settings(3e-3, weight_decay));
  for (int step = 0; step < 50; ++step) {
    torch_adam.zero_grad();
    loss_of(ref, step).backward();
    torch_adam.step();
    fused.zero_grad();
    loss_of(ours, step).backward();
    fused.step();
  }
  // the networks moved (50 steps of 3e-3) and stayed together up to float rounding
  EXPECT_GT(max_diff(*ours, *start), 0.05);
  EXPECT_LT(max_diff(*ours, *ref), 1e-5);
}

TEST(FusedAdam, StepsAsTorchAdam) { check_matches_torch(0.0); }

TEST(FusedAdam, StepsAsTorchAdamWithWeightDecay) { check_matches_torch(0.01); }

TEST(FusedAdam, LeavesParametersWithoutGradientAlone) {
  auto a = torch::ones({4}, torch::requires_grad());
  auto b = torch::ones({3}, torch::requires_grad());
  FusedAdam opt({a, b}, adam_settings(0.1));
  (a * 2).sum().backward();
  opt.step();
  EXPECT_LT(a.max().item<double>(), 1.0);
  EXPECT_EQ(b.min().item<double>(), 1.0);
  EXPECT_EQ(b.max().item<double>(), 1.0);
  opt.zero_grad();
  EXPECT_FALSE(a.grad().defined());
}

TEST(FusedAdam, ResumesExactlyFromItsArchive) {
  torch::manual_seed(1);
  auto net = make_mlp(5, {12, 12}, 3);
  FusedAdam opt(net->parameters(), adam_settings(1e-2));
  for (int step = 0; step < 5; ++step) {
    opt.zero_grad();
    loss_of(net, step).backward();
    opt.step();
  }
  auto copy = twin_of(net);
  FusedAdam resumed(copy->parameters(), adam_settings(1e-2));
  roundtrip(opt, resumed);
  for (int step = 5; step < 10; ++step) {
    opt.zero_grad();
    loss_of(net, step).backward();
    opt.step();
    resumed.zero_grad();
    loss_of(copy, step).backward();
    resumed.step();
  }
  EXPECT_EQ(max_diff(*net, *copy), 0.0);
}

TEST(FusedAdam, TakesOverTheMomentsOfATorchAdamArchive) {
  // checkpoints written before FusedAdam hold torch::optim::Adam's state
  torch::manual_seed(2);
  auto ref = make_mlp(5, {12, 12}, 3);
  torch::optim::Adam torch_adam(ref->parameters(), torch::optim::AdamOptions(1e-2));
  for (int step = 0; step < 5; ++step) {
    torch_adam.zero_grad();
    loss_of(ref, step).backward();
    torch_adam.step();
  }
  auto ours = twin_of(ref);
  FusedAdam fused(ours->parameters(), adam_settings(1e-2));
  roundtrip(torch_adam, fused);
  // A fresh optimizer would take a first step of ~lr on every weight; with the moments and
  // the step count carried over it follows torch's.
  for (int step = 5; step < 8; ++step) {
    torch_adam.zero_grad();
    loss_of(ref, step).backward();
    torch_adam.step();
    fused.zero_grad();
    loss_of(ours, step).backward();
    fused.step();
  }
  EXPECT_LT(max_diff(*ours, *ref), 1e-6);
}

TEST(FusedAdam, RefusesAnArchiveOfOtherShapes) {
  auto small = make_mlp(5, {12}, 3);
  FusedAdam a(small->parameters(), adam_settings(1e-3));
  auto big = make_mlp(5, {16}, 3);
  FusedAdam b(big->parameters(), adam_settings(1e-3));
  EXPECT_THROW(roundtrip(a, b), c10::Error);
}

TEST(FusedAdam, FindsANonFiniteGradient) {
  auto a = torch::ones({40}, torch::requires_grad());
  auto b = torch::ones({7}, torch::requires_grad());
  FusedAdam opt({a, b}, adam_settings(1e-3));
  EXPECT_TRUE(opt.grads_finite());  // no gradients yet
  (a * 3).sum().backward();
  EXPECT_TRUE(opt.grads_finite());
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    a.mutable_grad()[33] = bad;
    EXPECT_FALSE(opt.grads_finite()) << bad;
  }
  a.mutable_grad()[33] = std::numeric_limits<float>::max();  // large but finite
  EXPECT_TRUE(opt.grads_finite());
}

TEST(FrozenParams, PassesTheGradientThroughWithoutTheModulesOwn) {
  torch::manual_seed(3);
  auto actor = make_mlp(4, {8}, 2);
  auto critic = make_mlp(6, {8}, 1);
  auto x = torch::randn({10, 4});
  auto loss = [&] { return -critic->forward(torch::cat({x, actor->forward(x)}, 1)).mean(); };
  loss().backward();
  std::vector<torch::Tensor> want;
  for (auto& p : actor->parameters()) want.push_back(p.grad().clone());
  for (auto& p : actor->parameters()) p.mutable_grad().reset();
  for (auto& p : critic->parameters()) p.mutable_grad().reset();
  {
    FrozenParams fixed(*critic);
    loss().backward();
  }
  auto got = actor->parameters();
  for (size_t i = 0; i < got.size(); ++i) EXPECT_TRUE(torch::equal(got[i].grad(), want[i]));
  for (auto& p : critic->parameters()) {
    EXPECT_FALSE(p.grad().defined());
    EXPECT_TRUE(p.requires_grad());  // restored
  }
}

TEST(SoftUpdate, MovesTheTargetATauOfTheWay) {
  auto source = make_mlp(3, {4}, 1);
  auto target = make_mlp(3, {4}, 1);
  auto before = target->parameters()[0].clone();
  soft_update(*target, *source, 0.25);
  auto want = 0.75 * before + 0.25 * source->parameters()[0];
  EXPECT_LT((target->parameters()[0] - want).abs().max().item<double>(), 1e-7);
}

}  // namespace
}  // namespace dgrl
