#include "learning/distractor_model.h"

#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"
#include "core/rng.h"

namespace dgrl {
namespace {

constexpr int kPx = 16;
constexpr size_t kFrame = size_t(kPx) * kPx * 3;

// A random walk of a bright 4x4 square over 4 x 4 positions of a 16x16 frame (one view), with a
// flickering background row the actions do not touch; actions 0 left, 1 right, 2 up, 3 down.
struct Walk {
  std::vector<uint8_t> frames;
  std::vector<int> pos, action;
};
Walk walk(int n, uint64_t seed) {
  Walk w;
  Rng rng(seed);
  int x = 1, y = 1;
  for (int t = 0; t < n; ++t) {
    std::vector<uint8_t> f(kFrame, 20);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 3; ++k) f[((size_t(4 * y + r) * kPx) + 4 * x + c) * 3 + k] = 230;
    for (int c = 0; c < kPx; ++c) f[(size_t(15) * kPx + c) * 3] = uint8_t(rng.index(256));
    w.frames.insert(w.frames.end(), f.begin(), f.end());
    w.pos.push_back(4 * y + x);
    const int a = int(rng.index(4));
    w.action.push_back(a);
    if (a == 0) x = std::max(0, x - 1);
    if (a == 1) x = std::min(3, x + 1);
    if (a == 2) y = std::max(0, y - 1);
    if (a == 3) y = std::min(3, y + 1);
  }
  return w;
}

TEST(DistractorModel, TheInverseModelLearnsWhichMoveWasMade) {
  const Walk w = walk(400, 1);
  DistractorModelSettings s;
  s.max_k = 1;
  s.batch = 32;
  s.lr = 1e-3;
  DistractorModel m(kPx, 1, s, 0);
  Rng rng(2);
  double acc = 0;
  for (int step = 0; step < 250; ++step) {
    std::vector<int> idx, later, k, actions;
    for (int i = 0; i < s.batch; ++i) {
      const int t = int(rng.index(399));
      idx.push_back(t), later.push_back(t + 1), k.push_back(1), actions.push_back(w.action[t]);
    }
    const auto st = m.train_step(w.frames.data(), idx, later, k, actions);
    if (step >= 230) acc += st.accuracy / 20;
  }
  // moves into the border change nothing (about a quarter of them), so 1.0 is out of reach
  EXPECT_GT(acc, 0.6);
  const auto z = m.represent(w.frames.data(), {0, 1, 2});
  EXPECT_EQ(z.size(), size_t(3 * m.latent_dim()));
  EXPECT_EQ(m.codes(w.frames.data(), {0, 1}).size(), size_t(2 * m.groups()));
  EXPECT_THROW(m.decode_codes(std::vector<int64_t>(m.groups(), 0), 1), Error);
  EXPECT_THROW(m.train_step(w.frames.data(), {0}), Error);  // no pairs for the inverse model
}

TEST(DistractorModel, TheAutoencoderDecodesCodeTuplesAndTheVibReportsItsKl) {
  const Walk w = walk(64, 3);
  DistractorModelSettings s;
  s.objective = "autoencoder";
  s.vib = true;
  s.batch = 16;
  DistractorModel m(kPx, 1, s, 0);
  std::vector<int> idx(16);
  for (int i = 0; i < 16; ++i) idx[i] = i;
  const auto first = m.train_step(w.frames.data(), idx);
  EXPECT_GT(first.kl, 0);
  EXPECT_GT(first.task, 0);
  for (int i = 0; i < 30; ++i) m.train_step(w.frames.data(), idx);
  const auto codes = m.codes(w.frames.data(), {0, 1});
  const auto img = m.decode_codes(codes, 2);
  EXPECT_EQ(img.size(), 2 * kFrame);
  EXPECT_THROW(m.decode_codes({0}, 1), Error);
}

TEST(DistractorModel, TheSameSeedGivesTheSameRepresentation) {
  const Walk w = walk(64, 4);
  auto train = [&](uint64_t seed) {
    DistractorModelSettings s;
    s.objective = "autoencoder";
    s.dgrl = false;
    s.batch = 8;
    DistractorModel m(kPx, 1, s, seed);
    for (int i = 0; i < 5; ++i) m.train_step(w.frames.data(), {0, 1, 2, 3, 4, 5, 6, 7});
    return m.represent(w.frames.data(), {9, 10});
  };
  EXPECT_EQ(train(5), train(5));
  EXPECT_NE(train(5), train(6));
}

TEST(DistractorModel, BadSettingsAreOneLineErrors) {
  DistractorModelSettings s;
  EXPECT_THROW(DistractorModel(20, 1, s, 0), Error);  // not a multiple of 8
  s.objective = "contrastive";
  EXPECT_THROW(DistractorModel(16, 1, s, 0), Error);
}

}  // namespace
}  // namespace dgrl
