#pragma once
// Results over seeds as rliable reports them (Agarwal et al. 2021): the mean and the
// interquartile mean, each with a 95% percentile-bootstrap interval, and "k of n" seeds at or
// above a threshold. Percentile intervals are quantiles of resampled statistics of the values
// themselves, so they never leave the range of the data (a success rate's stays in [0, 1], a
// node count's above 0), which Student-t intervals over three seeds do not.
#include <cstdint>
#include <vector>

namespace dgrl {

struct SeedStats {
  int n = 0;                                  // values (seeds)
  double mean = 0, mean_lo = 0, mean_hi = 0;  // NaN for no values; lo = hi = mean for one
  double iqm = 0, iqm_lo = 0, iqm_hi = 0;     // interquartile mean (viz/plot.h iqm())
  double threshold = 0;                       // the k-of-n threshold
  int at_least = 0;                           // values >= threshold
};

struct BootstrapSettings {
  int reps = 2000;            // resamples (rliable: 2000 for its intervals)
  double confidence = 0.95;   // two-sided percentile interval
  uint64_t seed = 0x5eed5eedULL;  // the resampling stream: the same values give the same interval
};

// Bootstrap statistics of one task's values (one per seed).
SeedStats seed_stats(const std::vector<double>& values, double threshold = 0.8,
                     const BootstrapSettings& settings = {});

// The same over several tasks (rliable's aggregate over a suite): each resample draws every
// task's seeds from that task's own values (the stratified bootstrap), and the statistic pools
// the resampled values of all tasks. at_least counts over every task's values.
SeedStats stratified_stats(const std::vector<std::vector<double>>& tasks, double threshold = 0.8,
                           const BootstrapSettings& settings = {});

// The lo..hi percentile bootstrap interval of the mean alone (the plot's bands); NaN for no
// values.
void bootstrap_mean_interval(const std::vector<double>& values, double* lo, double* hi,
                             const BootstrapSettings& settings = {});

}  // namespace dgrl
