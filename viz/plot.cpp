#include "viz/plot.h"

#include "viz/stats.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <locale>
#include <sstream>

#include "core/error.h"
#include "viz/stats.h"
#include "core/xml.h"

namespace dgrl {
namespace {

// Tableau 10, as the graph pictures use: distinguishable categories, readable on white.
const char* const kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
constexpr int kPaletteSize = sizeof kPalette / sizeof kPalette[0];
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// t_{0.975}(dof) for dof = 1..30 (index dof - 1).
const double kT95[] = {12.7062047362, 4.3026527297, 3.1824463053, 2.7764451052, 2.5705818356,
                       2.4469118511,  2.3646242516, 2.3060041352, 2.2621571628, 2.2281388520,
                       2.2009851601,  2.1788128297, 2.1603686565, 2.1447866879, 2.1314495456,
                       2.1199052992,  2.1098155778, 2.1009220402, 2.0930240544, 2.0859634473,
                       2.0796138447,  2.0738730679, 2.0686576104, 2.0638985616, 2.0595385528,
                       2.0555294386,  2.0518305165, 2.0484071418, 2.0452296421, 2.0422724563};
constexpr int kT95Size = sizeof kT95 / sizeof kT95[0];

// Pixel coordinates: two decimals are far below what a screen shows. std::to_chars never looks
// at the locale.
std::string px(double v) {
  char buf[64];
  std::string s(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 2).ptr);
  s.erase(s.find_last_not_of('0') + 1);
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// Values in labels and hover text: `digits` significant digits ("0.5", "0.1235", "1e+06").
std::string num(double v, int digits = 4) {
  if (std::isnan(v)) return "nan";
  if (v == 0) return "0";  // also -0
  char buf[64];
  return std::string(
      buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits).ptr);
}

// format_steps with a chosen number of significant digits.
std::string steps_text(double v, int digits) {
  static const char* const kSuffix[] = {"", "k", "M", "G", "T"};
  int k = 0;
  // compare after rounding to `digits` digits, so 999999 becomes "1M", not "1e+03k"
  const double limit = 1000 - 0.5 * std::pow(10.0, 3 - digits);
  while (std::fabs(v) >= limit && k < 4) {
    v /= 1000;
    ++k;
  }
  return num(v, digits) + kSuffix[k];
}

// Round step for about `target` ticks over [lo, hi]: 1, 2 or 5 times a power of ten.
double nice_step(double lo, double hi, int target) {
  const double raw = (hi - lo) / target;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

// A data range widened to a positive width, for scaling.
void widen(double& lo, double& hi) {
  if (hi - lo > 1e-12 * std::max(1.0, std::fabs(hi))) return;
  const double d = lo == 0 ? 1 : std::fabs(lo) * 0.1;
  lo -= d;
  hi += d;
}

// Multiples of step within [lo, hi] (both ends included up to rounding).
std::vector<double> ticks(double lo, double hi, double step) {
  std::vector<double> out;
  const double eps = step * 1e-9;
  for (double k = std::ceil((lo - eps) / step); k * step <= hi + eps && out.size() < 100; ++k)
    out.push_back(std::fabs(k * step) < eps ? 0.0 : k * step);
  return out;
}

void check_series(const CurveGroup& g) {
  const std::string where = "curve_stats: group \"" + g.label + "\" seed ";
  for (size_t s = 0; s < g.seeds.size(); ++s) {
    const Series& r = g.seeds[s];
    const std::string seed = where + std::to_string(s);
    if (r.x.size() != r.y.size())
      throw Error(seed + " has " + std::to_string(r.x.size()) + " x values and " +
                  std::to_string(r.y.size()) + " y values; give one y per x");
    for (size_t i = 0; i < r.x.size(); ++i) {
      if (!std::isfinite(r.x[i]) || !std::isfinite(r.y[i]))
        throw Error(seed + " point " + std::to_string(i) + " is not finite (x " + num(r.x[i]) +
                    ", y " + num(r.y[i]) + "); drop such points first (read_metric_csv does)");
      if (i > 0 && !(r.x[i] > r.x[i - 1]))
        throw Error(seed + " x does not increase at point " + std::to_string(i) + " (" +
                    num(r.x[i - 1], 10) + " then " + num(r.x[i], 10) +
                    "); give each seed's points in increasing x, one per x");
    }
  }
}

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split_cells(const std::string& line) {
  std::vector<std::string> cells;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    cells.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) return cells;
    start = comma + 1;
  }
}

// A finite number in the C locale, the whole cell; nullopt otherwise.
std::optional<double> parse_number(const std::string& cell) {
  double v = 0;
  const char* end = cell.data() + cell.size();
  const auto r = std::from_chars(cell.data(), end, v);
  if (cell.empty() || r.ec != std::errc() || r.ptr != end || !std::isfinite(v)) return {};
  return v;
}

void check_options(const PlotOptions& opt) {
  const std::string where = "plot_svg: PlotOptions.";
  if (opt.width < 200)
    throw Error(where + "width (" + std::to_string(opt.width) + ") must be at least 200 px");
  if (opt.axes_height < 50)
    throw Error(where + "axes_height (" + std::to_string(opt.axes_height) +
                ") must be at least 50 px");
  if (!(opt.band_opacity >= 0 && opt.band_opacity <= 1))
    throw Error(where + "band_opacity must be in [0, 1]");
  if (!(opt.line_width > 0) || !std::isfinite(opt.line_width))
    throw Error(where + "line_width must be a finite number > 0");
  if (opt.max_hover_points < 0) throw Error(where + "max_hover_points must be >= 0");
  if (opt.y_range && !(std::isfinite((*opt.y_range)[0]) && std::isfinite((*opt.y_range)[1]) &&
                       (*opt.y_range)[0] < (*opt.y_range)[1]))
    throw Error(where + "y_range must be two finite numbers with lo < hi, e.g. {0, 1}");
}

}  // namespace

MeanCI mean_ci95(const std::vector<double>& values) {
  const int n = static_cast<int>(values.size());
  MeanCI m{kNaN, kNaN, kNaN, n};
  if (n == 0) return m;
  double sum = 0;
  for (double v : values) sum += v;
  m.mean = sum / n;
  if (n >= 2) {
    double ss = 0;
    for (double v : values) ss += (v - m.mean) * (v - m.mean);
    const double half = t_critical_95(n - 1) * std::sqrt(ss / (n - 1)) / std::sqrt(n);
    m.lo = m.mean - half;
    m.hi = m.mean + half;
  }
  return m;
}

double t_critical_95(int dof) {
  if (dof < 1)
    throw Error("t_critical_95: dof " + std::to_string(dof) +
                " must be >= 1 (a confidence interval needs at least 2 values)");
  if (dof <= kT95Size) return kT95[dof - 1];
  // Cornish-Fisher expansion of the t quantile around the normal one
  const double z = 1.959963984540054, v = dof;
  const double z2 = z * z, z3 = z2 * z, z5 = z3 * z2, z7 = z5 * z2, z9 = z7 * z2;
  return z + (z3 + z) / (4 * v) + (5 * z5 + 16 * z3 + 3 * z) / (96 * v * v) +
         (3 * z7 + 19 * z5 + 17 * z3 - 15 * z) / (384 * v * v * v) +
         (79 * z9 + 776 * z7 + 1482 * z5 - 1920 * z3 - 945 * z) / (92160 * v * v * v * v);
}

double iqm(std::vector<double> v) {
  if (v.empty()) return kNaN;
  for (double x : v) {
    if (!std::isfinite(x)) throw Error("iqm: value " + num(x) + " is not finite");
  }
  std::sort(v.begin(), v.end());
  const double n = static_cast<double>(v.size()), a = n / 4, b = 3 * n / 4;
  double sum = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    // overlap of value i's unit [i, i + 1) with the middle half [a, b)
    const double w = std::min<double>(i + 1, b) - std::max<double>(i, a);
    if (w > 0) sum += w * v[i];
  }
  return sum / (b - a);
}

CurveStats curve_stats(const CurveGroup& group) {
  check_series(group);
  CurveStats st;
  for (const Series& s : group.seeds) st.x.insert(st.x.end(), s.x.begin(), s.x.end());
  std::sort(st.x.begin(), st.x.end());
  st.x.erase(std::unique(st.x.begin(), st.x.end()), st.x.end());

  // grid points ascend, so each seed's segment index only moves forward
  std::vector<size_t> seg(group.seeds.size(), 0);
  std::vector<double> values;
  for (double gx : st.x) {
    values.clear();
    for (size_t s = 0; s < group.seeds.size(); ++s) {
      const Series& r = group.seeds[s];
      if (r.x.empty() || gx < r.x.front() || gx > r.x.back()) continue;
      size_t& i = seg[s];
      while (i + 1 < r.x.size() && r.x[i + 1] <= gx) ++i;
      if (r.x[i] == gx) {
        values.push_back(r.y[i]);
      } else {
        const double f = (gx - r.x[i]) / (r.x[i + 1] - r.x[i]);
        values.push_back(r.y[i] + f * (r.y[i + 1] - r.y[i]));
      }
    }
    const MeanCI m = mean_ci95(values);
    st.n.push_back(m.n);
    st.mean.push_back(m.mean);
    // the band: the percentile bootstrap of the mean, inside the values' own range
    double lo = kNaN, hi = kNaN;
    if (m.n >= 2) {
      BootstrapSettings b;
      b.reps = 1000;
      bootstrap_mean_interval(values, &lo, &hi, b);
    }
    st.lo.push_back(lo);
    st.hi.push_back(hi);
    st.iqm.push_back(iqm(values));
  }
  return st;
}

std::string format_steps(double steps) { return steps_text(steps, 3); }

std::string plot_svg(const std::vector<CurveGroup>& groups, const PlotOptions& opt) {
  check_options(opt);
  std::vector<CurveStats> stats;
  for (const CurveGroup& g : groups) stats.push_back(curve_stats(g));

  // data ranges over every group: means always, bands and IQMs when drawn
  double x_lo = INFINITY, x_hi = -INFINITY, y_lo = INFINITY, y_hi = -INFINITY;
  for (const CurveStats& st : stats) {
    for (size_t i = 0; i < st.x.size(); ++i) {
      x_lo = std::min(x_lo, st.x[i]);
      x_hi = std::max(x_hi, st.x[i]);
      std::vector<double> ys = {st.mean[i]};
      if (opt.show_iqm) ys.push_back(st.iqm[i]);
      if (opt.show_ci && st.n[i] >= 2) ys.insert(ys.end(), {st.lo[i], st.hi[i]});
      for (double y : ys) {
        y_lo = std::min(y_lo, y);
        y_hi = std::max(y_hi, y);
      }
    }
  }
  const bool has_data = x_lo <= x_hi;
  if (!has_data) {
    x_lo = y_lo = 0;
    x_hi = y_hi = 1;
  }
  widen(x_lo, x_hi);
  widen(y_lo, y_hi);
  // axes end at round values, so the last tick sits on the frame
  const double x_step = nice_step(x_lo, x_hi, 6);
  x_lo = std::floor(x_lo / x_step + 1e-9) * x_step;
  x_hi = std::ceil(x_hi / x_step - 1e-9) * x_step;
  double y_step;
  if (opt.y_range) {
    y_lo = (*opt.y_range)[0];
    y_hi = (*opt.y_range)[1];
    y_step = nice_step(y_lo, y_hi, 5);
  } else {
    y_step = nice_step(y_lo, y_hi, 5);
    y_lo = std::floor(y_lo / y_step + 1e-9) * y_step;
    y_hi = std::ceil(y_hi / y_step - 1e-9) * y_step;
  }

  // layout, px; all integers, so the clip id below is exact
  constexpr int kLeft = 64, kRight = 16, kTitleRow = 24, kLegendRow = 18;
  const int ax0 = kLeft, ay0 = 12 + (opt.title.empty() ? 0 : kTitleRow);
  const int aw = opt.width - kLeft - kRight, ah = opt.axes_height;
  const auto X = [&](double x) { return ax0 + (x - x_lo) / (x_hi - x_lo) * aw; };
  const auto Y = [&](double y) { return ay0 + ah - (y - y_lo) / (y_hi - y_lo) * ah; };

  // legend entries flow in rows under the x label; text width is estimated at 7 px a character
  std::vector<std::string> legend_text;
  for (size_t k = 0; k < groups.size(); ++k) {
    int seeds = 0;
    for (const Series& s : groups[k].seeds) seeds += !s.x.empty();
    const std::string label =
        groups[k].label.empty() ? "group " + std::to_string(k) : groups[k].label;
    legend_text.push_back(label + " (" + std::to_string(seeds) +
                          (seeds == 1 ? " seed)" : " seeds)"));
  }
  std::vector<std::array<double, 2>> legend_at;  // entry's x, row
  double lx = ax0;
  int rows = groups.empty() ? 0 : 1;
  for (const std::string& t : legend_text) {
    const double w = 30 + 7.0 * static_cast<double>(t.size()) + 18;
    if (lx > ax0 && lx + w > opt.width - kRight) {
      lx = ax0;
      ++rows;
    }
    legend_at.push_back({lx, static_cast<double>(rows - 1)});
    lx += w;
  }
  const int legend_top = ay0 + ah + 50;
  const bool key = !groups.empty() && (opt.show_ci || opt.show_iqm);
  const int height = legend_top + (rows + key) * kLegendRow + 8;

  std::ostringstream os;
  os.imbue(std::locale::classic());  // integers too: no digit grouping from a global locale
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << opt.width << "\" height=\""
     << height << "\" viewBox=\"0 0 " << opt.width << " " << height
     << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  // the id names the rectangle itself: SVGs inlined into one HTML page share one id space, and
  // two plots with the same id then also have the same clip rectangle
  const std::string clip = "dgrl-plot-clip-" + std::to_string(ax0) + "-" + std::to_string(ay0) +
                           "-" + std::to_string(aw) + "-" + std::to_string(ah);
  os << "<defs><clipPath id=\"" << clip << "\"><rect x=\"" << ax0 << "\" y=\"" << ay0
     << "\" width=\"" << aw << "\" height=\"" << ah << "\"/></clipPath></defs>\n";
  os << "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" << opt.width << "\" height=\""
     << height << "\" fill=\"#ffffff\"/>\n";
  if (!opt.title.empty()) {
    os << "<text class=\"title\" x=\"" << ax0 << "\" y=\"" << ay0 - 12
       << "\" font-size=\"15\" font-weight=\"bold\">" << xml_escape(opt.title) << "</text>\n";
  }

  // grid, frame, ticks and labels
  const std::vector<double> xt = ticks(x_lo, x_hi, x_step), yt = ticks(y_lo, y_hi, y_step);
  // enough digits that neighbouring ticks differ (a range of 1M..1.01M needs more than 3)
  const int x_digits =
      std::max(3, 1 + static_cast<int>(std::ceil(
                          std::log10(std::max(std::fabs(x_lo), std::fabs(x_hi)) / x_step + 1e-9))));
  const int y_digits =
      std::max(4, 1 + static_cast<int>(std::ceil(
                          std::log10(std::max(std::fabs(y_lo), std::fabs(y_hi)) / y_step + 1e-9))));
  os << "<g class=\"grid\" stroke=\"#e6e6e6\" stroke-width=\"1\">\n";
  for (double x : xt)
    os << "<line x1=\"" << px(X(x)) << "\" y1=\"" << ay0 << "\" x2=\"" << px(X(x)) << "\" y2=\""
       << ay0 + ah << "\"/>\n";
  for (double y : yt)
    os << "<line x1=\"" << ax0 << "\" y1=\"" << px(Y(y)) << "\" x2=\"" << ax0 + aw << "\" y2=\""
       << px(Y(y)) << "\"/>\n";
  os << "</g>\n";
  os << "<rect class=\"frame\" x=\"" << ax0 << "\" y=\"" << ay0 << "\" width=\"" << aw
     << "\" height=\"" << ah << "\" fill=\"none\" stroke=\"#888888\"/>\n";
  os << "<g class=\"x-ticks\" text-anchor=\"middle\" fill=\"#333333\">\n";
  for (double x : xt)
    os << "<text x=\"" << px(X(x)) << "\" y=\"" << ay0 + ah + 16 << "\">" << steps_text(x, x_digits)
       << "</text>\n";
  os << "</g>\n";
  os << "<g class=\"y-ticks\" text-anchor=\"end\" fill=\"#333333\">\n";
  for (double y : yt)
    os << "<text x=\"" << ax0 - 6 << "\" y=\"" << px(Y(y) + 4) << "\">" << num(y, y_digits)
       << "</text>\n";
  os << "</g>\n";
  os << "<text class=\"x-label\" x=\"" << px(ax0 + aw / 2.0) << "\" y=\"" << ay0 + ah + 36
     << "\" text-anchor=\"middle\">" << xml_escape(opt.x_label) << "</text>\n";
  if (!opt.y_label.empty()) {
    const double cy = ay0 + ah / 2.0;
    os << "<text class=\"y-label\" x=\"16\" y=\"" << px(cy) << "\" text-anchor=\"middle\" "
       << "transform=\"rotate(-90 16 " << px(cy) << ")\">" << xml_escape(opt.y_label)
       << "</text>\n";
  }
  if (!has_data) {
    os << "<text class=\"no-data\" x=\"" << px(ax0 + aw / 2.0) << "\" y=\"" << px(ay0 + ah / 2.0)
       << "\" text-anchor=\"middle\" fill=\"#888888\">no data</text>\n";
  }

  os << "<g class=\"curves\" clip-path=\"url(#" << clip << ")\">\n";
  for (size_t k = 0; k < groups.size(); ++k) {
    const CurveStats& st = stats[k];
    if (st.x.empty()) continue;
    const char* color = kPalette[k % kPaletteSize];
    const std::string& label = legend_text[k];
    const size_t last = st.x.size() - 1;
    os << "<g class=\"group\">\n";

    if (opt.show_ci) {
      // one closed subpath per run of points with an interval: upper edge forward, lower back
      std::string d;
      for (size_t i = 0; i <= last;) {
        if (st.n[i] < 2) {
          ++i;
          continue;
        }
        size_t j = i;
        while (j + 1 <= last && st.n[j + 1] >= 2) ++j;
        for (size_t a = i; a <= j; ++a)
          d += (a == i ? (d.empty() ? "M" : " M") : " L") + px(X(st.x[a])) + "," + px(Y(st.hi[a]));
        for (size_t a = j + 1; a-- > i;) d += " L" + px(X(st.x[a])) + "," + px(Y(st.lo[a]));
        d += " Z";
        i = j + 1;
      }
      if (!d.empty()) {
        os << "<path class=\"ci\" d=\"" << d << "\" fill=\"" << color << "\" fill-opacity=\""
           << num(opt.band_opacity) << "\" stroke=\"none\"><title>"
           << xml_escape(label + ": 95% confidence interval of the mean (Student t)")
           << "</title></path>\n";
      }
    }

    const auto polyline = [&](const std::vector<double>& y) {
      std::string points;
      for (size_t i = 0; i <= last; ++i)
        points += (i ? " " : "") + px(X(st.x[i])) + "," + px(Y(y[i]));
      return points;
    };
    const std::string at_last = "last point " + format_steps(st.x[last]) + " steps: ";
    if (opt.show_iqm) {
      os << "<polyline class=\"iqm\" points=\"" << polyline(st.iqm) << "\" fill=\"none\" stroke=\""
         << color << "\" stroke-width=\"" << px(std::max(1.0, opt.line_width * 0.6))
         << "\" stroke-dasharray=\"6 4\" stroke-linejoin=\"round\" stroke-linecap=\"round\">"
         << "<title>"
         << xml_escape(label + ": interquartile mean\n" + at_last + "IQM " + num(st.iqm[last]))
         << "</title></polyline>\n";
    }
    std::string ci_last =
        st.n[last] >= 2 ? ", 95% CI [" + num(st.lo[last]) + ", " + num(st.hi[last]) + "]" : "";
    os << "<polyline class=\"mean\" points=\"" << polyline(st.mean) << "\" fill=\"none\" stroke=\""
       << color << "\" stroke-width=\"" << px(opt.line_width)
       << "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"><title>"
       << xml_escape(label + ": mean\n" + at_last + "mean " + num(st.mean[last]) + ci_last +
                     " over " + std::to_string(st.n[last]) + " seeds")
       << "</title></polyline>\n";
    // one evaluation point is a polyline of zero length, which renderers draw as nothing
    // (a round cap on a zero-length line is not drawn by every one): a filled dot instead
    if (st.x.size() == 1) {
      os << "<circle class=\"point\" cx=\"" << px(X(st.x[0])) << "\" cy=\"" << px(Y(st.mean[0]))
         << "\" r=\"" << px(std::max(4.0, 2 * opt.line_width)) << "\" fill=\"" << color
         << "\" stroke=\"none\"/>\n";
    }

    if (static_cast<int>(st.x.size()) <= opt.max_hover_points) {
      os << "<g class=\"hover\" fill=\"#000000\" fill-opacity=\"0\">\n";
      for (size_t i = 0; i <= last; ++i) {
        std::string text = label + "\n" + format_steps(st.x[i]) + " steps (" + num(st.x[i], 10) +
                           ")\nmean " + num(st.mean[i]);
        if (st.n[i] >= 2) text += ", 95% CI [" + num(st.lo[i]) + ", " + num(st.hi[i]) + "]";
        text += "\nIQM " + num(st.iqm[i]) + ", " + std::to_string(st.n[i]) +
                (st.n[i] == 1 ? " seed" : " seeds");
        os << "<circle cx=\"" << px(X(st.x[i])) << "\" cy=\"" << px(Y(st.mean[i]))
           << "\" r=\"5\"><title>" << xml_escape(text) << "</title></circle>\n";
      }
      os << "</g>\n";
    }
    os << "</g>\n";
  }
  os << "</g>\n";

  if (!groups.empty()) {
    os << "<g class=\"legend\">\n";
    for (size_t k = 0; k < groups.size(); ++k) {
      const double x = legend_at[k][0], y = legend_top + legend_at[k][1] * kLegendRow;
      os << "<g class=\"legend-entry\"><line x1=\"" << px(x) << "\" y1=\"" << px(y + 8)
         << "\" x2=\"" << px(x + 24) << "\" y2=\"" << px(y + 8) << "\" stroke=\""
         << kPalette[k % kPaletteSize] << "\" stroke-width=\"" << px(opt.line_width)
         << "\"/><text x=\"" << px(x + 30) << "\" y=\"" << px(y + 12) << "\">"
         << xml_escape(legend_text[k]) << "</text></g>\n";
    }
    if (key) {
      std::string text = "solid: mean";
      if (opt.show_ci) text += "; band: 95% bootstrap CI of the mean";
      if (opt.show_iqm) text += "; dashed: interquartile mean";
      os << "<text class=\"legend-key\" x=\"" << ax0 << "\" y=\""
         << legend_top + rows * kLegendRow + 12 << "\" font-size=\"11\" fill=\"#555555\">"
         << xml_escape(text) << "</text>\n";
    }
    os << "</g>\n";
  }
  os << "</svg>\n";
  return os.str();
}

Series read_metric_csv(const std::string& csv_text, const std::string& x_column,
                       const std::string& y_column, const std::string& source) {
  std::istringstream in(csv_text);
  std::string line;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    if (!trim(line).empty()) header = split_cells(line);
  }
  if (header.empty())
    throw Error(source +
                ": no header row (the file is empty); expected a metrics.csv with "
                "column names in its first line");
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      std::string names;
      for (size_t i = 0; i < header.size(); ++i) names += (i ? ", " : "") + header[i];
      throw Error(source + ": no column \"" + name + "\"; the columns are: " + names +
                  " (pick one of them)");
    }
    return static_cast<size_t>(it - header.begin());
  };
  const size_t xc = column(x_column), yc = column(y_column);
  Series s;
  while (std::getline(in, line)) {
    if (trim(line).empty()) continue;
    const std::vector<std::string> cells = split_cells(line);
    if (cells.size() != header.size()) continue;
    const std::optional<double> x = parse_number(cells[xc]), y = parse_number(cells[yc]);
    if (!x || !y) continue;
    s.x.push_back(*x);
    s.y.push_back(*y);
  }
  return s;
}

}  // namespace dgrl
