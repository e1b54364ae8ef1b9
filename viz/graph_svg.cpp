#include "viz/graph_svg.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <locale>
#include <map>
#include <sstream>

#include "core/code_tuple.h"
#include "core/error.h"
#include "core/xml.h"

namespace dgrl {
namespace {

// Tableau 10: distinguishable categories, readable on white.
const char* const kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                "#edc948", "#b07aa1", "#ff9da7", "#9c755f", "#bab0ac"};
constexpr int kPaletteSize = sizeof kPalette / sizeof kPalette[0];
constexpr const char* kPlanColor = "#d81b60";  // not in the palette, so the plan stands out
constexpr int kMaxLegendEntries = 40;          // more values than this say "+N more"
constexpr double kPi = 3.14159265358979323846;

// Pixel coordinates: two decimals are far below what a screen shows. std::to_chars never looks
// at the locale.
std::string px(double v) {
  char buf[64];
  std::string s(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 2).ptr);
  s.erase(s.find_last_not_of('0') + 1);
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// Values in hover text: four significant digits ("2.5", "0.1235", "1e+06").
std::string num(double v) {
  char buf[64];
  return std::string(buf,
                     std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 4).ptr);
}

std::string point_text(const std::vector<double>& p) {
  std::string s = "(";
  for (size_t i = 0; i < p.size(); ++i) s += (i ? ", " : "") + num(p[i]);
  return s + ")";
}

// Caption text is laid out here, not by the viewer: SVG 1.1 text does not wrap, and the width
// of a line depends on the font the viewer has for "sans-serif" (rsvg-convert on Debian takes
// DejaVu Sans, wider than Arial or Helvetica). A line gets at most as many characters as fit at
// a conservative average advance in em: DejaVu Sans's digits are 0.64 em wide, and bold text
// runs about a tenth wider; mixed text averages below these.
constexpr double kCharEm = 0.65, kBoldCharEm = 0.75;

size_t chars_that_fit(double width_px, double font_px, double em) {
  return static_cast<size_t>(std::max(8.0, std::floor(width_px / (font_px * em))));
}

// UTF-8 code points, the unit of chars_that_fit (a continuation byte starts no character).
size_t code_points(const std::string& s) {
  return static_cast<size_t>(
      std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; }));
}

// The first n code points of s.
std::string first_code_points(const std::string& s, size_t n) {
  size_t i = 0, seen = 0;
  for (; i < s.size(); ++i)
    if ((s[i] & 0xC0) != 0x80 && seen++ == n) break;
  return s.substr(0, i);
}

// `text` broken at spaces into lines of at most max_chars code points (a longer word is cut),
// at most max_lines of them: what does not fit ends the last line with an ellipsis.
std::vector<std::string> wrap(const std::string& text, size_t max_chars, size_t max_lines) {
  std::vector<std::string> words;
  std::istringstream in(text);
  for (std::string w; in >> w;) {
    while (code_points(w) > max_chars) {
      const std::string head = first_code_points(w, max_chars);
      words.push_back(head);
      w.erase(0, head.size());
    }
    words.push_back(w);
  }
  std::vector<std::string> lines;
  for (const std::string& w : words) {
    if (!lines.empty() && code_points(lines.back()) + 1 + code_points(w) <= max_chars)
      lines.back() += " " + w;
    else
      lines.push_back(w);
  }
  if (lines.size() > max_lines) {
    lines.resize(max_lines);
    std::string& last = lines.back();
    if (code_points(last) + 1 > max_chars) last = first_code_points(last, max_chars - 1);
    last += "\xE2\x80\xA6";  // U+2026, the ellipsis
  }
  return lines;
}

double gx(const GraphNode& n) { return n.mean_goal.empty() ? 0.0 : n.mean_goal[0]; }
double gy(const GraphNode& n) { return n.mean_goal.size() < 2 ? 0.0 : n.mean_goal[1]; }

void check_options(const GoalGraph& g, const SvgOptions& opt) {
  const std::string where = "graph_to_svg: SvgOptions.";
  if (opt.margin < 0 || opt.width <= 2 * opt.margin)
    throw Error(where + "width (" + std::to_string(opt.width) + ") must exceed 2 * margin (" +
                std::to_string(opt.margin) + "), and margin must be >= 0");
  if (!(opt.min_node_radius > 0) || !(opt.max_node_radius >= opt.min_node_radius) ||
      !std::isfinite(opt.max_node_radius))
    throw Error(where + "min_node_radius and max_node_radius must be finite with 0 < min <= max");
  if (!(opt.edge_opacity >= 0 && opt.edge_opacity <= 1))
    throw Error(where + "edge_opacity must be in [0, 1]");
  if (!(opt.edge_width > 0) || !std::isfinite(opt.edge_width))
    throw Error(where + "edge_width must be a finite number > 0");
  if (opt.max_edges < 0) throw Error(where + "max_edges must be >= 0 (0: all edges)");
  const int groups = g.num_nodes() == 0 ? 0 : static_cast<int>(g.node(0).code.size());
  if (opt.color_group < 0 || (g.num_nodes() > 0 && opt.color_group >= groups))
    throw Error(where + "color_group " + std::to_string(opt.color_group) +
                " is not a code group; the graph's codes have " + std::to_string(groups) +
                " groups (use 0.." + std::to_string(groups - 1) + ")");
  for (size_t k = 0; k < opt.plan.size(); ++k) {
    if (opt.plan[k] < 0 || opt.plan[k] >= g.num_nodes())
      throw Error(where + "plan[" + std::to_string(k) + "] = " + std::to_string(opt.plan[k]) +
                  " is not a node index; the graph has " + std::to_string(g.num_nodes()) +
                  " nodes");
  }
  for (const auto* p : {&opt.start, &opt.goal}) {
    if (*p && !(std::isfinite((**p)[0]) && std::isfinite((**p)[1])))
      throw Error(where + (p == &opt.start ? "start" : "goal") + " must be a finite 2-d point");
  }
  for (size_t k = 0; k < opt.trajectory.size(); ++k)
    if (!std::isfinite(opt.trajectory[k][0]) || !std::isfinite(opt.trajectory[k][1]))
      throw Error(where + "trajectory[" + std::to_string(k) + "] must be a finite 2-d point");
}

// World box shown by the map.
Rect view_bounds(const GoalGraph& g, const MazeSpec* maze, const SvgOptions& opt) {
  if (maze) return maze->bounds();
  std::vector<std::array<double, 2>> pts;
  for (const GraphNode& n : g.nodes()) pts.push_back({gx(n), gy(n)});
  if (opt.start) pts.push_back(*opt.start);
  if (opt.goal) pts.push_back(*opt.goal);
  if (pts.empty()) return {0, 0, 1, 1};
  Rect b{pts[0][0], pts[0][1], pts[0][0], pts[0][1]};
  for (const auto& p : pts) {
    b.x_min = std::min(b.x_min, p[0]);
    b.x_max = std::max(b.x_max, p[0]);
    b.y_min = std::min(b.y_min, p[1]);
    b.y_max = std::max(b.y_max, p[1]);
  }
  // a single point or a line (goal_dim 1) still needs an area to scale into
  const auto widen = [](double& lo, double& hi) {
    if (hi - lo < 1e-9) {
      lo -= 0.5;
      hi += 0.5;
    }
  };
  widen(b.x_min, b.x_max);
  widen(b.y_min, b.y_max);
  return b;
}

}  // namespace

std::string graph_to_svg(const GoalGraph& g, const MazeSpec* maze, const SvgOptions& opt) {
  check_options(g, opt);
  const Rect b = view_bounds(g, maze, opt);
  const double m = opt.margin;
  const double world_w = b.x_max - b.x_min, world_h = b.y_max - b.y_min;
  // fit the longer side into width - 2 * margin: a tall maze does not make a huge picture
  const double s = (opt.width - 2 * m) / std::max(world_w, world_h);
  const double map_w = world_w * s, map_h = world_h * s;
  const double ox = (opt.width - map_w) / 2;
  const auto X = [&](double x) { return ox + (x - b.x_min) * s; };
  const auto Y = [&](double y) { return m + (b.y_max - y) * s; };  // world y up, SVG y down

  long long max_visits = 0;
  for (const GraphNode& n : g.nodes()) max_visits = std::max(max_visits, n.visits);
  std::vector<double> radius;
  for (const GraphNode& n : g.nodes()) {
    const double f = max_visits > 0 ? std::sqrt(static_cast<double>(std::max(0LL, n.visits)) /
                                                static_cast<double>(max_visits))
                                    : 0.0;
    radius.push_back(opt.min_node_radius + (opt.max_node_radius - opt.min_node_radius) * f);
  }
  const auto color = [&](const GraphNode& n) {
    return kPalette[n.code[opt.color_group] % kPaletteSize];
  };

  // the usable edges to draw, in index order (the most observed max_edges of them)
  std::vector<int> drawn;
  for (int e = 0; e < g.num_edges(); ++e)
    if (g.usable(e)) drawn.push_back(e);
  const long long usable = static_cast<long long>(drawn.size());
  if (opt.max_edges > 0 && usable > opt.max_edges) {
    auto more_seen = [&](int a, int b) {
      return g.edge(a).count != g.edge(b).count ? g.edge(a).count > g.edge(b).count : a < b;
    };
    std::nth_element(drawn.begin(), drawn.begin() + opt.max_edges, drawn.end(), more_seen);
    drawn.resize(static_cast<size_t>(opt.max_edges));
    std::sort(drawn.begin(), drawn.end());
  }

  // legend and caption go below the map; lay them out first to know the height
  std::map<int, int> group_values;  // code[color_group] -> nodes with it
  for (const GraphNode& n : g.nodes()) ++group_values[n.code[opt.color_group]];
  constexpr double kRow = 16, kEntryW = 56, kCaptionRow = 18;
  const int per_row = std::max(1, static_cast<int>((opt.width - 2 * m) / kEntryW));
  const int entries = std::min(static_cast<int>(group_values.size()), kMaxLegendEntries);
  const int more = static_cast<int>(group_values.size()) - entries;
  const int legend_rows =
      g.num_nodes() == 0 ? 0 : 1 + (entries + (more > 0) + per_row - 1) / per_row;
  const double legend_top = m + map_h + 12;
  const double caption_top = legend_top + legend_rows * kRow + 6;
  // the caption: the title (bold 14 px) and the counts (11 px), each wrapped to the map's width
  const double text_w = opt.width - 2 * m;
  const std::vector<std::string> title_lines =
      wrap(opt.title, chars_that_fit(text_w, 14, kBoldCharEm), 3);
  const std::string counts =
      std::to_string(g.num_nodes()) + " nodes, " + std::to_string(usable) + " of " +
      std::to_string(g.num_edges()) + " edges usable" +
      (static_cast<long long>(drawn.size()) < usable
           ? " (the " + std::to_string(drawn.size()) + " most observed drawn)"
           : "") +
      (opt.plan.empty() ? "" : ", plan of " + std::to_string(opt.plan.size()) + " nodes") +
      (maze ? ", maze " + maze->name : "");
  const std::vector<std::string> count_lines = wrap(counts, chars_that_fit(text_w, 11, kCharEm), 3);
  const int caption_rows = static_cast<int>(title_lines.size() + count_lines.size());
  const double height = caption_top + caption_rows * kCaptionRow + m / 2;

  std::ostringstream os;
  os.imbue(std::locale::classic());  // integers too: no digit grouping from a global locale
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << opt.width << "\" height=\""
     << px(height) << "\" viewBox=\"0 0 " << opt.width << " " << px(height)
     << "\" font-family=\"sans-serif\">\n";
  os << "<defs><marker id=\"dgrl-arrow\" viewBox=\"0 0 10 10\" refX=\"10\" refY=\"5\" "
        "markerWidth=\"5\" markerHeight=\"5\" orient=\"auto\"><path d=\"M0,0 L10,5 L0,10 z\" "
        "fill=\"#555\"/></marker></defs>\n";
  os << "<rect class=\"background\" x=\"0\" y=\"0\" width=\"" << opt.width << "\" height=\""
     << px(height) << "\" fill=\"#ffffff\"/>\n";
  os << "<rect class=\"frame\" x=\"" << px(ox) << "\" y=\"" << px(m) << "\" width=\"" << px(map_w)
     << "\" height=\"" << px(map_h) << "\" fill=\"#fafafa\" stroke=\"#cccccc\"/>\n";

  // a world rectangle; walls are many and carry no <title>
  const auto rect = [&](const char* cls, const Rect& r, const char* title) {
    os << "<rect class=\"" << cls << "\" x=\"" << px(X(r.x_min)) << "\" y=\"" << px(Y(r.y_max))
       << "\" width=\"" << px((r.x_max - r.x_min) * s) << "\" height=\""
       << px((r.y_max - r.y_min) * s) << "\"";
    if (title)
      os << "><title>" << title << "</title></rect>\n";
    else
      os << "/>\n";
  };
  if (maze) {
    os << "<g class=\"walls\" fill=\"#3c3c3c\">\n";
    for (const Rect& r : maze->wall_rects()) rect("wall", r, nullptr);
    os << "</g>\n";
  }
  // a chasm is a hole in the floor, a block an obstacle the ant can move: both under the graph
  if (!opt.features.chasms.empty()) {
    os << "<g class=\"chasms\" fill=\"#9ecae1\" stroke=\"#4a7fa8\" stroke-dasharray=\"4 3\">\n";
    for (const Rect& r : opt.features.chasms) rect("chasm", r, "chasm (no floor)");
    os << "</g>\n";
  }
  if (!opt.features.blocks.empty()) {
    os << "<g class=\"blocks\" fill=\"#c49a6c\" fill-opacity=\"0.6\" stroke=\"#7a5530\">\n";
    for (const Rect& r : opt.features.blocks) rect("block", r, "movable block (start)");
    os << "</g>\n";
  }

  // edges under the nodes; the group opacity also fades the arrowheads
  os << "<g class=\"edges\" stroke=\"#555\" stroke-width=\"" << px(opt.edge_width)
     << "\" opacity=\"" << num(opt.edge_opacity) << "\">\n";
  for (int e : drawn) {
    const GraphEdge& edge = g.edge(e);
    const GraphNode &a = g.node(edge.from), &c = g.node(edge.to);
    double x1 = X(gx(a)), y1 = Y(gy(a)), x2 = X(gx(c)), y2 = Y(gy(c));
    const double dx = x2 - x1, dy = y2 - y1, len = std::hypot(dx, dy);
    const double ra = radius[edge.from], rc = radius[edge.to];
    if (len > ra + rc + 2) {
      const double ux = dx / len, uy = dy / len;
      // a -> b and b -> a sit side by side, not on top of each other, and end at the rims
      const double sx = -uy * 1.5, sy = ux * 1.5;
      x1 += ux * ra + sx;
      y1 += uy * ra + sy;
      x2 += -ux * (rc + 1) + sx;
      y2 += -uy * (rc + 1) + sy;
    }
    os << "<line class=\"edge\" x1=\"" << px(x1) << "\" y1=\"" << px(y1) << "\" x2=\"" << px(x2)
       << "\" y2=\"" << px(y2) << "\" marker-end=\"url(#dgrl-arrow)\"><title>"
       << xml_escape(to_string(a.code) + " -> " + to_string(c.code) + "\ncount " +
                     std::to_string(edge.count) + ", mean steps " + num(edge.mean_steps) +
                     ", min steps " + std::to_string(edge.min_steps) + "\ncost " + num(edge.cost))
       << "</title></line>\n";
  }
  os << "</g>\n";

  os << "<g class=\"nodes\" stroke=\"#ffffff\" stroke-width=\"0.8\">\n";
  for (int i = 0; i < g.num_nodes(); ++i) {
    const GraphNode& n = g.node(i);
    os << "<circle class=\"node\" cx=\"" << px(X(gx(n))) << "\" cy=\"" << px(Y(gy(n))) << "\" r=\""
       << px(radius[i]) << "\" fill=\"" << color(n) << "\"><title>"
       << xml_escape("node " + std::to_string(i) + ": code " + to_string(n.code) + "\nvisits " +
                     std::to_string(n.visits) + "\nprototype " + point_text(n.mean_goal))
       << "</title></circle>\n";
  }
  os << "</g>\n";

  if (opt.trajectory.size() >= 2) {
    std::string points;
    for (size_t k = 0; k < opt.trajectory.size(); ++k) {
      points += (k ? " " : "") + px(X(opt.trajectory[k][0])) + "," + px(Y(opt.trajectory[k][1]));
    }
    os << "<polyline class=\"trajectory\" points=\"" << points
       << "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1.5\" opacity=\"0.8\"><title>"
       << xml_escape("trajectory: " + std::to_string(opt.trajectory.size()) + " steps")
       << "</title></polyline>\n";
  }

  if (!opt.plan.empty()) {
    std::string points, text = "plan:";
    for (size_t k = 0; k < opt.plan.size(); ++k) {
      const GraphNode& n = g.node(opt.plan[k]);
      points += (k ? " " : "") + px(X(gx(n))) + "," + px(Y(gy(n)));
      text += (k ? " -> " : " ") + to_string(n.code);
    }
    // one point: repeat it, so the round cap draws a dot
    if (opt.plan.size() == 1) points += " " + points;
    os << "<polyline class=\"plan\" points=\"" << points << "\" fill=\"none\" stroke=\""
       << kPlanColor
       << "\" stroke-width=\"4\" stroke-linejoin=\"round\" stroke-linecap=\"round\" "
          "opacity=\"0.85\"><title>"
       << xml_escape(text) << "</title></polyline>\n";
  }

  const double mk = std::max(6.0, opt.max_node_radius * 0.8);  // marker size, px
  if (opt.start) {
    const double x = X((*opt.start)[0]), y = Y((*opt.start)[1]);
    os << "<polygon class=\"start\" points=\"" << px(x) << "," << px(y - mk) << " "
       << px(x + mk * 0.87) << "," << px(y + mk * 0.5) << " " << px(x - mk * 0.87) << ","
       << px(y + mk * 0.5) << "\" fill=\"#2ca02c\" stroke=\"#000000\" stroke-width=\"1\"><title>"
       << xml_escape("start " + point_text({(*opt.start)[0], (*opt.start)[1]}))
       << "</title></polygon>\n";
  }
  if (opt.goal) {
    const double x = X((*opt.goal)[0]), y = Y((*opt.goal)[1]);
    std::string points;
    for (int k = 0; k < 10; ++k) {
      const double r = k % 2 ? mk * 0.45 : mk, a = -kPi / 2 + k * kPi / 5;
      points += (k ? " " : "") + px(x + r * std::cos(a)) + "," + px(y + r * std::sin(a));
    }
    os << "<polygon class=\"goal\" points=\"" << points
       << "\" fill=\"#ffd700\" stroke=\"#000000\" stroke-width=\"1\"><title>"
       << xml_escape("goal " + point_text({(*opt.goal)[0], (*opt.goal)[1]}))
       << "</title></polygon>\n";
  }

  if (legend_rows > 0) {
    os << "<g class=\"legend\" font-size=\"11\">\n";
    os << "<text x=\"" << px(m) << "\" y=\"" << px(legend_top + 11) << "\">node colour: code group "
       << opt.color_group << " (value mod " << kPaletteSize << " colours)</text>\n";
    int k = 0;
    for (const auto& [value, count] : group_values) {
      if (k == entries) break;
      const double x = m + (k % per_row) * kEntryW, y = legend_top + (1 + k / per_row) * kRow;
      os << "<rect class=\"legend-swatch\" x=\"" << px(x) << "\" y=\"" << px(y + 2)
         << "\" width=\"10\" height=\"10\" fill=\"" << kPalette[value % kPaletteSize]
         << "\"><title>" << count << (count == 1 ? " node" : " nodes")
         << "</title></rect><text x=\"" << px(x + 14) << "\" y=\"" << px(y + 11) << "\">" << value
         << "</text>\n";
      ++k;
    }
    if (more > 0) {
      const double x = m + (k % per_row) * kEntryW, y = legend_top + (1 + k / per_row) * kRow;
      os << "<text x=\"" << px(x) << "\" y=\"" << px(y + 11) << "\">+" << more << " more</text>\n";
    }
    os << "</g>\n";
  }

  os << "<g class=\"caption\">\n";
  double cy = caption_top;
  const auto caption_line = [&](const std::string& line, const std::string& full,
                                const char* style) {
    cy += kCaptionRow;
    os << "<text x=\"" << px(m) << "\" y=\"" << px(cy - 4) << "\" " << style << ">"
       << xml_escape(line);
    // a line cut short keeps the whole text as its hover title
    if (line.size() >= 3 && line.compare(line.size() - 3, 3, "\xE2\x80\xA6") == 0)
      os << "<title>" << xml_escape(full) << "</title>";
    os << "</text>\n";
  };
  for (const std::string& line : title_lines)
    caption_line(line, opt.title, "class=\"title\" font-size=\"14\" font-weight=\"bold\"");
  for (const std::string& line : count_lines)
    caption_line(line, counts, "class=\"counts\" font-size=\"11\" fill=\"#555\"");
  os << "</g>\n";
  os << "</svg>\n";
  return os.str();
}

}  // namespace dgrl
