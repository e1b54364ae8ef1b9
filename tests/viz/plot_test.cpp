#include "viz/plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <locale>
#include <string>
#include <vector>

#include "test_util.h"

namespace dgrl {
namespace {

TEST(Iqm, MiddleHalfOfEightValues) {
  EXPECT_DOUBLE_EQ(iqm({1, 2, 3, 4, 5, 6, 7, 8}), 4.5);         // mean of 3..6
  EXPECT_DOUBLE_EQ(iqm({8, 1, 7, 2, 6, 3, 5, 4}), 4.5);         // order does not matter
  EXPECT_DOUBLE_EQ(iqm({0, 0, 3, 5, 100, 100, 100, 1e9}), 52);  // (3 + 5 + 100 + 100) / 4
}

TEST(Iqm, FourValuesKeepTheMiddleTwo) {
  EXPECT_DOUBLE_EQ(iqm({10, 1, 4, 2}), 3);  // [n/4, 3n/4) = [1, 3): values 2 and 4
}

TEST(Iqm, FractionalWeightsAtTheQuartiles) {
  // n = 5: [1.25, 3.75) gives weights 0, .75, 1, .75, 0 over 2.5 units
  EXPECT_DOUBLE_EQ(iqm({1, 2, 3, 4, 100}), (0.75 * 2 + 3 + 0.75 * 4) / 2.5);
  // n = 6: [1.5, 4.5) gives weights 0, .5, 1, 1, .5, 0 over 3 units
  EXPECT_DOUBLE_EQ(iqm({0, 0, 1, 1, 1, 10}), (0.5 * 0 + 1 + 1 + 0.5 * 1) / 3);
  // n = 3: [.75, 2.25) gives .25, 1, .25 over 1.5 units
  EXPECT_DOUBLE_EQ(iqm({0, 3, 30}), (0.25 * 0 + 3 + 0.25 * 30) / 1.5);
}

TEST(Iqm, SmallAndEmpty) {
  EXPECT_DOUBLE_EQ(iqm({7}), 7);
  EXPECT_DOUBLE_EQ(iqm({2, 4}), 3);
  EXPECT_TRUE(std::isnan(iqm({})));
  EXPECT_NE(error_of([] { iqm({1, NAN}); }).find("not finite"), std::string::npos);
}

TEST(TCritical, KnownValues) {
  EXPECT_NEAR(t_critical_95(1), 12.706, 5e-4);
  EXPECT_NEAR(t_critical_95(2), 4.303, 5e-4);
  EXPECT_NEAR(t_critical_95(10), 2.228, 5e-4);
  EXPECT_NEAR(t_critical_95(30), 2.042, 5e-4);
  // past the table: the expansion, continuous with it and tending to the normal quantile
  EXPECT_NEAR(t_critical_95(31), 2.039513, 1e-6);
  EXPECT_NEAR(t_critical_95(60), 2.000298, 1e-6);
  EXPECT_NEAR(t_critical_95(120), 1.979930, 1e-6);
  EXPECT_NEAR(t_critical_95(1000000), 1.9599664, 1e-6);
  for (int d = 1; d < 200; ++d) EXPECT_GT(t_critical_95(d), t_critical_95(d + 1)) << d;
  EXPECT_NE(error_of([] { t_critical_95(0); }).find("dof 0 must be >= 1"), std::string::npos);
}

TEST(CurveStats, InterpolatesOnTheUnionGrid) {
  CurveGroup g{"a", {{{0, 10, 20}, {0, 1, 2}}, {{0, 5, 20}, {2, 3, 6}}}};
  const CurveStats st = curve_stats(g);
  ASSERT_EQ(st.x, (std::vector<double>{0, 5, 10, 20}));
  EXPECT_EQ(st.n, (std::vector<int>{2, 2, 2, 2}));
  // seed 0 at 5: 0.5; seed 1 at 10: 3 + (6 - 3) * 5 / 15 = 4
  const std::vector<double> mean = {1, (0.5 + 3) / 2, (1 + 4) / 2.0, 4};
  for (size_t i = 0; i < mean.size(); ++i) {
    EXPECT_DOUBLE_EQ(st.mean[i], mean[i]) << i;
    EXPECT_DOUBLE_EQ(st.iqm[i], mean[i]) << i;  // two values: IQM is their mean
  }
  // two values a, b: resampled means are a, (a + b) / 2 or b with 1/4, 1/2, 1/4, so the 95%
  // percentile-bootstrap band is [min, max] of the two (a t-interval would reach far beyond)
  EXPECT_DOUBLE_EQ(st.lo[0], 0);
  EXPECT_DOUBLE_EQ(st.hi[0], 2);
}

TEST(CurveStats, SeedsOfDifferentLengths) {
  // seed 1 stops at 10 and seed 2 starts at 10: neither is extrapolated
  CurveGroup g{"b", {{{0, 10, 20, 30}, {1, 1, 1, 1}}, {{0, 10}, {3, 3}}, {{10, 30}, {5, 7}}}};
  const CurveStats st = curve_stats(g);
  ASSERT_EQ(st.x, (std::vector<double>{0, 10, 20, 30}));
  EXPECT_EQ(st.n, (std::vector<int>{2, 3, 2, 2}));
  EXPECT_DOUBLE_EQ(st.mean[0], 2);
  EXPECT_DOUBLE_EQ(st.mean[1], 3);
  EXPECT_DOUBLE_EQ(st.mean[2], (1 + 6) / 2.0);
  EXPECT_DOUBLE_EQ(st.mean[3], 4);

  // a point with one seed has no interval
  CurveGroup h{"c", {{{0, 10}, {1, 2}}, {{0}, {3}}}};
  const CurveStats one = curve_stats(h);
  EXPECT_EQ(one.n, (std::vector<int>{2, 1}));
  EXPECT_TRUE(std::isfinite(one.lo[0]));
  EXPECT_TRUE(std::isnan(one.lo[1]));
  EXPECT_TRUE(std::isnan(one.hi[1]));
  EXPECT_DOUBLE_EQ(one.mean[1], 2);
  EXPECT_DOUBLE_EQ(one.iqm[1], 2);
}

TEST(CurveStats, IntervalShrinksWithMoreSeeds) {
  // seeds alternate 0 and 1 at every step: the spread stays, the interval of the mean narrows
  // (a percentile bootstrap over 2-4 seeds still spans the values' whole range)
  double prev = INFINITY;
  for (int seeds : {2, 4, 8, 16, 32}) {
    CurveGroup g{"s", {}};
    for (int k = 0; k < seeds; ++k) g.seeds.push_back({{0, 1}, {k % 2 * 1.0, k % 2 * 1.0}});
    const CurveStats st = curve_stats(g);
    const double width = st.hi[1] - st.lo[1];
    EXPECT_LE(width, prev) << seeds;
    if (seeds >= 8) {
      EXPECT_LT(width, 1.0) << seeds;
    }
    if (seeds >= 16) {
      EXPECT_LT(width, prev) << seeds;
    }
    EXPECT_LT(st.lo[1], st.mean[1]);
    EXPECT_GT(st.hi[1], st.mean[1]);
    prev = width;
  }
}

TEST(CurveStats, EmptyAndBadSeries) {
  EXPECT_TRUE(curve_stats({"none", {}}).x.empty());
  EXPECT_TRUE(curve_stats({"empty", {{}, {}}}).x.empty());
  std::string e = error_of([] { curve_stats({"g", {{{0, 1}, {0, 1}}, {{0, 1}, {0}}}}); });
  EXPECT_NE(e.find("group \"g\" seed 1 has 2 x values and 1 y values"), std::string::npos) << e;
  e = error_of([] { curve_stats({"g", {{{0, 2, 1}, {0, 1, 2}}}}); });
  EXPECT_NE(e.find("seed 0 x does not increase at point 2"), std::string::npos) << e;
  e = error_of([] { curve_stats({"g", {{{0, 1}, {0, NAN}}}}); });
  EXPECT_NE(e.find("point 1 is not finite"), std::string::npos) << e;
}

TEST(FormatSteps, Suffixes) {
  EXPECT_EQ(format_steps(0), "0");
  EXPECT_EQ(format_steps(500), "500");
  EXPECT_EQ(format_steps(2500), "2.5k");
  EXPECT_EQ(format_steps(250000), "250k");
  EXPECT_EQ(format_steps(1e6), "1M");
  EXPECT_EQ(format_steps(1.25e6), "1.25M");
  EXPECT_EQ(format_steps(999999), "1M");
  EXPECT_EQ(format_steps(-2000), "-2k");
}

std::vector<CurveGroup> two_groups() {
  CurveGroup a{"graph <vq>", {}}, b{"flat", {}};
  for (int s = 0; s < 3; ++s) {
    Series r;
    for (int i = 0; i <= 10; ++i) {
      r.x.push_back(i * 100000.0);
      r.y.push_back(std::min(1.0, i * 0.1 + s * 0.05));
    }
    a.seeds.push_back(r);
  }
  b.seeds.push_back({{0, 500000, 1000000}, {0, 0.2, 0.3}});
  return {a, b};
}

TEST(PlotSvg, OneMeanLinePerGroupWithLegendAndTitles) {
  PlotOptions opt;
  opt.title = "success & steps";
  opt.y_label = "eval/success_rate";
  opt.y_range = {{0, 1}};
  const std::string svg = plot_svg(two_groups(), opt);
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  const auto means = elements(svg, "polyline class=\"mean\"");
  ASSERT_EQ(means.size(), 2u);
  for (const auto& m : means) EXPECT_NE(m.find("<title>"), std::string::npos);
  EXPECT_NE(means[0].find("#4e79a7"), std::string::npos);  // one colour per group
  EXPECT_NE(means[1].find("#f28e2b"), std::string::npos);
  EXPECT_EQ(count(svg, "class=\"iqm\""), 2);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  // the band needs >= 2 seeds: only group 0 has one
  EXPECT_EQ(count(svg, "<path class=\"ci\""), 1);
  // legend with label (escaped) and seed count; title and axis labels
  EXPECT_NE(svg.find(">graph &lt;vq&gt; (3 seeds)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">flat (1 seed)</text>"), std::string::npos);
  EXPECT_NE(svg.find(">success &amp; steps</text>"), std::string::npos);
  EXPECT_NE(svg.find(">eval/success_rate</text>"), std::string::npos);
  EXPECT_NE(svg.find(">env steps</text>"), std::string::npos);
  // x ticks with suffixes, y ticks of the fixed range
  EXPECT_NE(svg.find(">1M</text>"), std::string::npos);
  EXPECT_NE(svg.find(">200k</text>"), std::string::npos);
  EXPECT_NE(svg.find(">0.2</text>"), std::string::npos);
  EXPECT_NE(svg.find(">1</text>"), std::string::npos);
  // hover targets, one per grid point, each with its statistics
  EXPECT_EQ(count(svg, "<circle "), 11 + 3);
  EXPECT_NE(svg.find("1M steps (1000000)\nmean 1, 95% CI"), std::string::npos);
  EXPECT_NE(svg.find("clip-path=\"url(#dgrl-plot-clip-"), std::string::npos);
  // tags balance (every element here has a closing tag or closes itself)
  EXPECT_EQ(count(svg, "<g"), count(svg, "</g>"));
  EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
  EXPECT_EQ(count(svg, "<title>"), count(svg, "</title>"));
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(PlotSvg, OptionsTurnPartsOff) {
  PlotOptions opt;
  opt.show_ci = false;
  opt.show_iqm = false;
  opt.max_hover_points = 5;  // group 0 has 11 points, group 1 has 3
  const std::string svg = plot_svg(two_groups(), opt);
  EXPECT_EQ(count(svg, "class=\"mean\""), 2);
  EXPECT_EQ(count(svg, "class=\"iqm\""), 0);
  EXPECT_EQ(count(svg, "class=\"ci\""), 0);
  EXPECT_EQ(count(svg, "<circle "), 3);
  EXPECT_EQ(svg.find("legend-key"), std::string::npos);
}

TEST(PlotSvg, EmptyGroupsAndNoData) {
  const std::string none = plot_svg({}, {});
  EXPECT_NE(none.find(">no data</text>"), std::string::npos);
  EXPECT_EQ(count(none, "class=\"mean\""), 0);
  const std::string empty = plot_svg({{"nothing yet", {{}}}, two_groups()[1]}, {});
  EXPECT_EQ(count(empty, "class=\"mean\""), 1);
  EXPECT_NE(empty.find(">nothing yet (0 seeds)</text>"), std::string::npos);
  // a single point still draws (a dot), and a flat curve still gets a y range
  const std::string dot = plot_svg({{"one", {{{5000}, {0.5}}}}}, {});
  EXPECT_EQ(count(dot, "class=\"mean\""), 1);
  // a line through one point has no length: a filled dot in the group's colour marks it
  ASSERT_EQ(count(dot, "<circle class=\"point\""), 1) << dot;
  const size_t at = dot.find("<circle class=\"point\"");
  const std::string point = dot.substr(at, dot.find("/>", at) - at);
  EXPECT_NE(point.find("fill=\"#4e79a7\""), std::string::npos) << point;
  EXPECT_NE(point.find(" r=\"4\""), std::string::npos) << point;  // 2 * line_width 2
  // inside the axes (the marker is in the clipped curves group, like the lines)
  EXPECT_LT(dot.find("<g class=\"curves\""), at);
  // curves of two points or more are lines and get no marker
  EXPECT_EQ(count(plot_svg(two_groups(), {}), "class=\"point\""), 0);
  EXPECT_EQ(dot.find("nan"), std::string::npos);
  EXPECT_EQ(dot.find("inf"), std::string::npos);
}

// Decimal comma and digit grouping, as a German global locale would give streams.
struct CommaNumbers : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

TEST(PlotSvg, CLocaleNumbers) {
  const std::locale saved =
      std::locale::global(std::locale(std::locale::classic(), new CommaNumbers));
  PlotOptions opt;
  opt.width = 1200;
  const std::string svg = plot_svg(two_groups(), opt);
  std::locale::global(saved);
  EXPECT_NE(svg.find("width=\"1200\""), std::string::npos);
  EXPECT_NE(svg.find(">0.2</text>"), std::string::npos);
  EXPECT_EQ(svg.find("1.200"), std::string::npos);
  EXPECT_EQ(svg.find(">0,2</text>"), std::string::npos);
}

TEST(PlotSvg, BadOptions) {
  PlotOptions opt;
  opt.y_range = {{1, 1}};
  EXPECT_NE(error_of([&] { plot_svg({}, opt); }).find("PlotOptions.y_range"), std::string::npos);
  opt = {};
  opt.width = 10;
  EXPECT_NE(error_of([&] { plot_svg({}, opt); }).find("PlotOptions.width (10)"), std::string::npos);
  opt = {};
  opt.band_opacity = 2;
  EXPECT_NE(error_of([&] { plot_svg({}, opt); }).find("band_opacity"), std::string::npos);
  const std::string e = error_of([] { plot_svg({{"bad", {{{1, 0}, {0, 0}}}}}, {}); });
  EXPECT_NE(e.find("group \"bad\" seed 0 x does not increase"), std::string::npos) << e;
}

const char* const kCsv =
    "step,episodes,eval/success_rate,eval/mean_steps\r\n"
    "1000,10,0,500\r\n"
    "2000,20,nan,480\n"
    "\n"
    "3000,30,0.25\n"  // cut off: wrong cell count
    "4000,40,0.5,300\n"
    "5000,50, 0.75 ,200\n"
    "6000,60,x,100\n"
    "7000,70,1,90";  // no final newline

TEST(ReadMetricCsv, ColumnsAndSkippedRows) {
  const Series s = read_metric_csv(kCsv, "step", "eval/success_rate", "run/metrics.csv");
  EXPECT_EQ(s.x, (std::vector<double>{1000, 4000, 5000, 7000}));
  EXPECT_EQ(s.y, (std::vector<double>{0, 0.5, 0.75, 1}));
  const Series m = read_metric_csv(kCsv, "episodes", "eval/mean_steps", "run/metrics.csv");
  EXPECT_EQ(m.x, (std::vector<double>{10, 20, 40, 50, 60, 70}));
  EXPECT_EQ(m.y, (std::vector<double>{500, 480, 300, 200, 100, 90}));
  EXPECT_TRUE(read_metric_csv("step,a\n", "step", "a", "x.csv").x.empty());
}

TEST(ReadMetricCsv, Errors) {
  std::string e = error_of([] { read_metric_csv(kCsv, "step", "eval/succes", "run/metrics.csv"); });
  EXPECT_NE(e.find("run/metrics.csv: no column \"eval/succes\"; the columns are: step, episodes, "
                   "eval/success_rate, eval/mean_steps"),
            std::string::npos)
      << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  e = error_of([] { read_metric_csv(kCsv, "steps", "eval/success_rate", "a.csv"); });
  EXPECT_NE(e.find("a.csv: no column \"steps\""), std::string::npos) << e;
  e = error_of([] { read_metric_csv("\n\n", "step", "y", "empty.csv"); });
  EXPECT_NE(e.find("empty.csv: no header row"), std::string::npos) << e;
}

TEST(ReadMetricCsv, FeedsCurveStats) {
  const Series s = read_metric_csv(kCsv, "step", "eval/success_rate", "m.csv");
  const CurveStats st = curve_stats({"run", {s, s}});
  EXPECT_EQ(st.x, s.x);
  EXPECT_DOUBLE_EQ(st.mean[2], 0.75);
  EXPECT_DOUBLE_EQ(st.hi[2], 0.75);  // identical seeds: zero width
}

}  // namespace
}  // namespace dgrl
