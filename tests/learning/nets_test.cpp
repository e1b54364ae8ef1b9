// nets: one row through an MLP without libtorch's ops gives the network's own output.
#include "learning/nets.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "learning/threads.h"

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

}  // namespace
}  // namespace dgrl
