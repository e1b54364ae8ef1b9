#include "learning/probes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"

namespace dgrl {
namespace {

// 400 rows: informative, feature 0 holds the class and feature 1 the target; else both are noise
struct Rows {
  std::vector<float> x;
  std::vector<int> cls;
  std::vector<float> target;
  std::vector<int> train, test;
};
Rows rows(bool informative) {
  Rows r;
  Rng rng(3);
  for (int i = 0; i < 400; ++i) {
    const int c = i % 4;
    const float t = float(i) / 400.f;
    r.cls.push_back(c);
    r.target.push_back(t);
    r.x.push_back(informative ? float(c) + 0.1f * float(rng.normal()) : float(rng.uniform()));
    r.x.push_back(informative ? t : float(rng.normal()));
    (i % 5 == 4 ? r.test : r.train).push_back(i);
  }
  return r;
}

ProbeSettings quick() {
  ProbeSettings s;
  s.steps = 600;
  return s;
}

TEST(Probes, AccuracyReadsAClassThatIsThereAndChanceWhenItIsNot) {
  const auto a = rows(true), b = rows(false);
  EXPECT_GT(probe_accuracy(a.x, 2, a.cls, 4, a.train, a.test, quick(), 1), 0.9);
  EXPECT_LT(probe_accuracy(b.x, 2, b.cls, 4, b.train, b.test, quick(), 1), 0.45);
}

TEST(Probes, RSquaredIsNearOneForATargetThatIsThereAndNearZeroWhenItIsNot) {
  const auto a = rows(true), b = rows(false);
  EXPECT_GT(probe_r2(a.x, 2, a.target, a.train, a.test, quick(), 1), 0.9);
  const double none = probe_r2(b.x, 2, b.target, b.train, b.test, quick(), 1);
  EXPECT_LT(none, 0.2);
  EXPECT_GT(none, -0.5);
}

TEST(Probes, AConstantFeatureDoesNotBlowUp) {
  auto a = rows(false);
  for (size_t i = 0; i < a.x.size(); i += 2) a.x[i] = 1.f;
  for (int t : a.test) a.x[2 * t] = 1.5f;  // differs only on the test rows
  const double r2 = probe_r2(a.x, 2, a.target, a.train, a.test, quick(), 1);
  EXPECT_TRUE(std::isfinite(r2));
  EXPECT_GT(r2, -2.0);
}

TEST(Probes, DecoderReconstructsFramesItsInputDetermines) {
  // 16x16 one-view frames whose brightness is the feature
  const int px = 16, n = 200;
  std::vector<uint8_t> frames(size_t(n) * px * px * 3);
  std::vector<float> x(n);
  std::vector<int> train, test;
  for (int i = 0; i < n; ++i) {
    x[i] = float(i % 10);
    for (int p = 0; p < px * px * 3; ++p)
      frames[size_t(i) * px * px * 3 + p] = uint8_t(25 * (i % 10));
    (i % 5 == 4 ? test : train).push_back(i);
  }
  ProbeSettings s = quick();
  s.steps = 300;
  const double mse = probe_decoder_mse(x, 1, frames.data(), 1, px, train, test, s, 1);
  EXPECT_LT(mse, 0.01);  // the frames' own variance is about 0.08
}

}  // namespace
}  // namespace dgrl
