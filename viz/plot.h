#pragma once
// Learning curves over seeds without a plotting library: per-step statistics across seeds (mean,
// a 95% confidence interval of the mean, the interquartile mean) and a standalone SVG line chart
// of them, plus the metrics.csv reader that feeds both. A curve is a few hundred evaluations of a
// handful of seeds, so everything here is exact and simple rather than fast.
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace dgrl {

// One seed's curve: x = env steps, y = the metric at those steps. x must increase strictly (a
// metrics.csv has one row per evaluation step); x.size() == y.size().
struct Series {
  std::vector<double> x, y;
};

// The seeds of one configuration, drawn as one colour and labelled `label` in the legend.
struct CurveGroup {
  std::string label;
  std::vector<Series> seeds;
};

// Statistics at each point of the group's grid: the union of its seeds' x values, ascending.
// At grid point i, n[i] seeds cover x[i] (x[i] lies within the seed's own first..last x; seeds
// are never extrapolated, so a seed that stopped early drops out of later points) and each one's
// value is linearly interpolated between its two neighbouring points.
//   mean[i]        mean of those n[i] values
//   lo[i], hi[i]   95% percentile-bootstrap interval of the mean (viz/stats.h, 1000
//                  resamples), which stays within the values' range; NaN where n[i] == 1 (one
//                  value says nothing about the spread)
//   iqm[i]         interquartile mean of the values (see iqm())
struct CurveStats {
  std::vector<double> x, mean, lo, hi, iqm;
  std::vector<int> n;
};

// Two-sided 95% critical value of Student's t with `dof` degrees of freedom (the 0.975 quantile):
// 12.706 for 1, 2.228 for 10, approaching 1.960. Exact table to 30, a Cornish-Fisher expansion
// beyond (error < 1e-7). Throws dgrl::Error for dof < 1.
double t_critical_95(int dof);

// Mean of `values` and the 95% Student-t confidence interval of the mean. n = values.size();
// mean is NaN for no values, lo and hi NaN for fewer than two.
struct MeanCI {
  double mean, lo, hi;
  int n;
};
MeanCI mean_ci95(const std::vector<double>& values);

// Interquartile mean: the mean of the middle 50% of the values. Sorted values are laid end to
// end on [0, n), each one unit wide, and [n/4, 3n/4) is averaged, so a value straddling a
// quartile counts with the fraction inside (n = 5: weights 0, .75, 1, .75, 0). For n divisible by
// 4 this is scipy.stats.trim_mean(v, 0.25), rliable's IQM; for other n it moves smoothly where
// trim_mean jumps. NaN for no values; throws dgrl::Error for a non-finite value.
double iqm(std::vector<double> v);

// Throws dgrl::Error naming the group and seed for x/y of different lengths, non-finite values
// or x that does not increase strictly. Seeds without points are ignored; no seeds: all empty.
CurveStats curve_stats(const CurveGroup& group);

// Env steps for axis labels: 0, 500, 2.5k, 250k, 1M, 1.25M (at most 3 significant digits).
std::string format_steps(double steps);

struct PlotOptions {
  int width = 720;        // px of the whole picture
  int axes_height = 320;  // px of the plotting area; the picture's height adds title, axis
                          // labels and legend rows
  std::string title;      // bold, above the axes; empty: none
  std::string x_label = "env steps";
  std::string y_label;                           // the metric, e.g. "eval/success_rate"
  std::optional<std::array<double, 2>> y_range;  // fixed [lo, hi] (e.g. {0, 1} for success
                                                 // rates); unset: fit the data (means, bands, IQMs)
                                                 // to round tick values. Lines leaving a fixed
                                                 // range are clipped at the axes.
  bool show_ci = true;                           // shaded 95% CI band where a point has >= 2 seeds
  bool show_iqm = true;       // IQM as a dashed line over the mean (robust to one odd seed)
  double band_opacity = 0.2;  // 0..1; bands overlap when groups are close and must stay readable
  double line_width = 2;      // px of the mean line (the IQM line is thinner)
  // An invisible hover target with the point's statistics at every grid point, while a group has
  // at most this many points (thousands of targets make the file large and slow to open).
  int max_hover_points = 500;
};

// A complete SVG document: the axes with round ticks (x labelled with format_steps), light grid
// lines, the title, and for each group in palette order: <path class="ci"> (the band, one
// subpath per run of points with >= 2 seeds), <polyline class="mean">, <polyline class="iqm">,
// each with a <title> that browsers show on hover, and a legend entry "label (N seeds)", where N
// counts the seeds with points. A group without points gets its legend entry and nothing else.
// Numbers are written in the C locale. Throws dgrl::Error for bad options (sizes, opacity, a
// y_range that is not finite with lo < hi) and for bad series as curve_stats does.
std::string plot_svg(const std::vector<CurveGroup>& groups, const PlotOptions& opt = {});

// One Series from the text of a metrics.csv: the first non-empty line names the columns, each
// later line is one row of comma-separated numbers (no quoting; metrics.csv has none). Rows with
// a different number of cells (a line cut off by a kill) are skipped, and so are rows whose x or
// y cell is not a finite number (e.g. "nan" before the first evaluation). Rows keep file order.
// Throws dgrl::Error naming `source` (the file name, for the message) when there is no header or
// a column is missing, listing the columns the file has.
Series read_metric_csv(const std::string& csv_text, const std::string& x_column,
                       const std::string& y_column, const std::string& source);

}  // namespace dgrl
