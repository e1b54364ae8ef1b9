// Bootstrap statistics over seeds: intervals that stay inside the values' range (where Student-t
// intervals over three seeds leave [0, 1]), the IQM, k of n, the stratified aggregate, and the
// same interval for the same values.
#include "viz/stats.h"

#include <gtest/gtest.h>

#include <cmath>

#include "viz/plot.h"

namespace dgrl {
namespace {

TEST(SeedStats, IntervalsStayInsideTheRangeOfTheValues) {
  // three seeds of a success rate: the t-interval is [-0.75, 2.06]-like, the bootstrap's is not
  const std::vector<double> v = {0.0, 0.66, 1.0};
  const MeanCI t = mean_ci95(v);
  EXPECT_LT(t.lo, 0.0);
  EXPECT_GT(t.hi, 1.0);
  const SeedStats s = seed_stats(v);
  EXPECT_EQ(s.n, 3);
  EXPECT_NEAR(s.mean, 0.5533333, 1e-6);
  EXPECT_GE(s.mean_lo, 0.0);
  EXPECT_LE(s.mean_hi, 1.0);
  EXPECT_LE(s.mean_lo, s.mean);
  EXPECT_GE(s.mean_hi, s.mean);
  EXPECT_GE(s.iqm_lo, 0.0);
  EXPECT_LE(s.iqm_hi, 1.0);
  EXPECT_EQ(s.at_least, 1);  // only 1.0 reaches 0.8
}

TEST(SeedStats, AgreeingSeedsGiveAPointInterval) {
  const SeedStats s = seed_stats({0.9, 0.9, 0.9, 0.9, 0.9});
  EXPECT_DOUBLE_EQ(s.mean_lo, 0.9);
  EXPECT_DOUBLE_EQ(s.mean_hi, 0.9);
  EXPECT_DOUBLE_EQ(s.iqm, 0.9);
  EXPECT_EQ(s.at_least, 5);
}

TEST(SeedStats, TheSameValuesGiveTheSameIntervalAndMoreResamplesConverge) {
  const std::vector<double> v = {0.2, 0.4, 0.9, 1.0, 0.7};
  const SeedStats a = seed_stats(v), b = seed_stats(v);
  EXPECT_EQ(a.mean_lo, b.mean_lo);
  EXPECT_EQ(a.iqm_hi, b.iqm_hi);
  // the percentile interval of the mean of 5 values approaches mean -+ 1.96 sd/sqrt(n) (biased
  // sd: the bootstrap's): within a few hundredths with many resamples
  BootstrapSettings many;
  many.reps = 200000;
  const SeedStats c = seed_stats(v, 0.8, many);
  double m = 0, ss = 0;
  for (double x : v) m += x / v.size();
  for (double x : v) ss += (x - m) * (x - m) / v.size();
  const double half = 1.96 * std::sqrt(ss / v.size());
  EXPECT_NEAR(c.mean_lo, m - half, 0.04);
  EXPECT_NEAR(c.mean_hi, std::min(1.0, m + half), 0.04);
}

TEST(SeedStats, OneOrNoValue) {
  const SeedStats one = seed_stats({0.4});
  EXPECT_DOUBLE_EQ(one.mean_lo, 0.4);
  EXPECT_DOUBLE_EQ(one.mean_hi, 0.4);
  EXPECT_TRUE(std::isnan(seed_stats({}).mean));
}

TEST(SeedStats, StratifiedResamplesWithinEachTask) {
  // task A always 0, task B always 1: any stratified resample has half zeros and half ones, so
  // the interval of the pooled mean is the point 0.5 (an unstratified bootstrap's would not be)
  const SeedStats s = stratified_stats({{0, 0, 0}, {1, 1, 1}});
  EXPECT_DOUBLE_EQ(s.mean, 0.5);
  EXPECT_DOUBLE_EQ(s.mean_lo, 0.5);
  EXPECT_DOUBLE_EQ(s.mean_hi, 0.5);
  EXPECT_EQ(s.at_least, 3);
  EXPECT_EQ(s.n, 6);
}

TEST(CurveStats, BandsStayInsideTheValuesRange) {
  CurveGroup g{"g", {{{0, 1}, {0.0, 0.0}}, {{0, 1}, {1.0, 0.66}}, {{0, 1}, {0.0, 1.0}}}};
  const CurveStats st = curve_stats(g);
  for (size_t i = 0; i < st.x.size(); ++i) {
    EXPECT_GE(st.lo[i], 0.0);
    EXPECT_LE(st.hi[i], 1.0);
  }
}

}  // namespace
}  // namespace dgrl
