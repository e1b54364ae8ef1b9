#include "viz/stats.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/rng.h"
#include "viz/plot.h"

namespace dgrl {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// the q-quantile of sorted values, linearly interpolated between order statistics (numpy's
// default, which rliable's percentile intervals use)
double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(pos));
  const size_t j = std::min(i + 1, sorted.size() - 1);
  return sorted[i] + (pos - static_cast<double>(i)) * (sorted[j] - sorted[i]);
}

void check(const std::vector<std::vector<double>>& tasks, const BootstrapSettings& s) {
  if (s.reps < 1) throw Error("bootstrap: reps must be >= 1");
  if (!(s.confidence > 0 && s.confidence < 1))
    throw Error("bootstrap: confidence must be in (0, 1)");
  for (const auto& t : tasks)
    for (double v : t)
      if (!std::isfinite(v)) throw Error("bootstrap: a value is not finite");
}

}  // namespace

SeedStats stratified_stats(const std::vector<std::vector<double>>& tasks, double threshold,
                           const BootstrapSettings& settings) {
  check(tasks, settings);
  SeedStats st;
  st.threshold = threshold;
  std::vector<double> all;
  for (const auto& t : tasks) all.insert(all.end(), t.begin(), t.end());
  st.n = static_cast<int>(all.size());
  for (double v : all) st.at_least += v >= threshold;
  if (all.empty()) {
    st.mean = st.mean_lo = st.mean_hi = st.iqm = st.iqm_lo = st.iqm_hi = kNaN;
    return st;
  }
  st.mean = mean_of(all);
  st.iqm = iqm(all);
  Rng rng(settings.seed);
  std::vector<double> means(settings.reps), iqms(settings.reps), draw(all.size());
  for (int r = 0; r < settings.reps; ++r) {
    size_t at = 0;
    for (const auto& t : tasks)
      for (size_t i = 0; i < t.size(); ++i) draw[at++] = t[rng.index(t.size())];
    means[r] = mean_of(draw);
    iqms[r] = iqm(draw);
  }
  std::sort(means.begin(), means.end());
  std::sort(iqms.begin(), iqms.end());
  const double a = (1 - settings.confidence) / 2;
  st.mean_lo = quantile(means, a);
  st.mean_hi = quantile(means, 1 - a);
  st.iqm_lo = quantile(iqms, a);
  st.iqm_hi = quantile(iqms, 1 - a);
  return st;
}

SeedStats seed_stats(const std::vector<double>& values, double threshold,
                     const BootstrapSettings& settings) {
  return stratified_stats({values}, threshold, settings);
}

void bootstrap_mean_interval(const std::vector<double>& values, double* lo, double* hi,
                             const BootstrapSettings& settings) {
  const SeedStats s = seed_stats(values, 0, settings);
  *lo = s.mean_lo;
  *hi = s.mean_hi;
}

}  // namespace dgrl
