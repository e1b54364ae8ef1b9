#include "viz/report.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <locale>
#include <sstream>

#include "core/error.h"
#include "core/xml.h"

namespace dgrl {
namespace {

// Inside <style>, which XHTML parses as XML: no '<' and no '&' here.
const char* const kCss = R"(
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; color: #222;
  max-width: 1120px; margin: 0 auto; padding: 0 20px 48px; line-height: 1.45; }
h1 { font-size: 1.6em; margin: 28px 0 4px; }
h2 { font-size: 1.25em; margin: 36px 0 10px; padding-bottom: 4px; border-bottom: 1px solid #ddd; }
h3 { font-size: 1.02em; margin: 18px 0 6px; }
.note { color: #555; margin: 0 0 8px; }
nav a { margin-right: 14px; color: #4e79a7; text-decoration: none; }
nav a:hover { text-decoration: underline; }
table { border-collapse: collapse; margin: 8px 0 18px; font-size: 0.94em; }
th, td { padding: 4px 12px; border-bottom: 1px solid #e4e4e4; text-align: left; }
th { background: #f4f5f7; font-weight: 600; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.unfinished td { color: #999; }
code { font-size: 0.92em; color: #555; }
figure { margin: 10px 0 26px; }
figure svg, figure img, figure video { max-width: 100%; height: auto; display: block; }
figcaption { color: #555; font-size: 0.9em; margin-top: 4px; }
.cards { display: flex; flex-wrap: wrap; gap: 8px 28px; }
details { margin: 6px 0; }
summary { cursor: pointer; }
pre { background: #f7f7f8; border: 1px solid #eee; padding: 8px 12px; overflow-x: auto;
  font-size: 0.84em; line-height: 1.35; }
.empty { color: #888; font-style: italic; }
)";

// Tableau 10 blue, as the first curve and the graph pictures use.
constexpr const char* kBarColor = "#4e79a7";

std::string esc(const std::string& s) { return xml_escape(s); }

// Pixel sizes: one decimal, trailing zeros dropped ("165", "82.5").
std::string px(double v) {
  char buf[64];
  std::string s(buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, 1).ptr);
  s.erase(s.find_last_not_of('0') + 1);
  if (s.back() == '.') s.pop_back();
  return s;
}

std::string fixed(double v, int decimals) {
  char buf[64];
  return std::string(
      buf, std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals).ptr);
}

// Cell text of a final_eval field: strings as they are, numbers with `decimals` (or as JSON
// writes them when decimals < 0), anything else as JSON; "-" when missing.
std::string field(const nlohmann::json& j, const char* key, int decimals = -1) {
  if (!j.is_object() || !j.contains(key) || j.at(key).is_null()) return "-";
  const nlohmann::json& v = j.at(key);
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number() && decimals >= 0) {
    const double d = v.get<double>();
    if (std::isfinite(d)) return fixed(d, decimals);
  }
  return v.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

bool is_number(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// The <svg ...>...</svg> element of an SVG document (an XML declaration or a comment before it
// would show up as text in HTML), or an Error naming `what`.
std::string svg_element(const std::string& svg, const std::string& what) {
  const size_t begin = svg.find("<svg");
  const size_t end = svg.rfind("</svg>");
  if (begin == std::string::npos || end == std::string::npos || end < begin)
    throw Error("report_html: " + what +
                " is not an SVG document (no <svg ...>...</svg>); pass plot_svg's or "
                "graph_to_svg's output");
  return svg.substr(begin, end + 6 - begin);
}

std::string media_mime(const ReportMedia& m, const std::string& kind, const std::string& what) {
  const std::string mime = m.mime.empty() ? (kind == "image" ? "image/png" : "video/mp4") : m.mime;
  const bool ok = mime.size() > kind.size() + 1 &&
                  mime.compare(0, kind.size() + 1, kind + "/") == 0 &&
                  std::all_of(mime.begin(), mime.end(), [](char c) {
                    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '/' ||
                           c == '.' || c == '+' || c == '-';
                  });
  if (!ok)
    throw Error("report_html: " + what + ".mime \"" + mime + "\" is not an " + kind +
                " MIME type; use e.g. " + (kind == "image" ? "\"image/png\"" : "\"video/mp4\""));
  if (m.bytes.empty()) throw Error("report_html: " + what + " has no bytes; read the file first");
  return mime;
}

void check_input(const ReportInput& in) {
  for (size_t r = 0; r < in.runs.size(); ++r) {
    const ReportRun& run = in.runs[r];
    const std::string what = "runs[" + std::to_string(r) + "] (" + quoted(run.name) + ")";
    if (!run.final_eval.is_null() && !run.final_eval.is_object())
      throw Error("report_html: " + what +
                  ".final_eval must be a JSON object (final_eval.json) or null for an "
                  "unfinished run, not " +
                  std::string(run.final_eval.type_name()));
    if (!run.graph_svg.empty()) svg_element(run.graph_svg, what + ".graph_svg");
    for (size_t g = 0; g < run.codebook.size(); ++g) {
      const CodebookUsage& u = run.codebook[g];
      if (u.used < 0 || u.size < 0 || (u.size > 0 && u.used > u.size))
        throw Error("report_html: " + what + ".codebook[" + std::to_string(g) + "] has used " +
                    std::to_string(u.used) + " and size " + std::to_string(u.size) +
                    "; need 0 <= used <= size (size 0: unknown)");
    }
  }
  for (size_t c = 0; c < in.curves.size(); ++c)
    svg_element(in.curves[c].svg,
                "curves[" + std::to_string(c) + "] (" + quoted(in.curves[c].metric) + ").svg");
  for (size_t r = 1; r < in.compare_table.size(); ++r) {
    if (in.compare_table[r].size() != in.compare_table[0].size())
      throw Error("report_html: compare_table row " + std::to_string(r) + " has " +
                  std::to_string(in.compare_table[r].size()) + " cells and the header " +
                  std::to_string(in.compare_table[0].size()) +
                  "; give every row one cell per header column");
  }
  for (size_t i = 0; i < in.images.size(); ++i)
    media_mime(in.images[i], "image", "images[" + std::to_string(i) + "]");
  for (size_t i = 0; i < in.videos.size(); ++i)
    media_mime(in.videos[i], "video", "videos[" + std::to_string(i) + "]");
}

void empty_note(std::ostringstream& os, const std::string& text) {
  os << "<p class=\"empty\">" << esc(text) << "</p>\n";
}

void summary_section(std::ostringstream& os, const ReportInput& in) {
  os << "<section id=\"summary\">\n<h2>Summary</h2>\n";
  if (in.runs.empty() && in.compare_table.empty()) empty_note(os, "No runs.");
  if (!in.runs.empty()) {
    os << "<table class=\"runs\">\n<thead><tr><th>run</th><th>env</th><th>high level</th>"
          "<th>protocol</th><th>success rate</th><th>mean steps</th></tr></thead>\n<tbody>\n";
    for (const ReportRun& run : in.runs) {
      const nlohmann::json& j = run.final_eval;
      os << "<tr" << (j.is_null() ? " class=\"unfinished\"" : "") << "><td>" << esc(run.name);
      if (!run.dir.empty()) os << "<br/><code>" << esc(run.dir) << "</code>";
      os << "</td><td>" << esc(field(j, "env")) << "</td><td>" << esc(field(j, "high_level"))
         << "</td><td>"
         << esc(j.is_null() ? "not finished (no final_eval.json)" : field(j, "protocol"))
         << "</td><td class=\"num\">" << esc(field(j, "success_rate", 3))
         << "</td><td class=\"num\">" << esc(field(j, "mean_steps", 1)) << "</td></tr>\n";
    }
    os << "</tbody>\n</table>\n";
  }
  if (!in.compare_table.empty()) {
    os << "<table class=\"compare\">\n<thead><tr>";
    for (const std::string& h : in.compare_table[0]) os << "<th>" << esc(h) << "</th>";
    os << "</tr></thead>\n<tbody>\n";
    for (size_t r = 1; r < in.compare_table.size(); ++r) {
      os << "<tr>";
      for (const std::string& c : in.compare_table[r])
        os << (is_number(c) ? "<td class=\"num\">" : "<td>") << esc(c) << "</td>";
      os << "</tr>\n";
    }
    os << "</tbody>\n</table>\n";
  }
  os << "</section>\n";
}

void curves_section(std::ostringstream& os, const ReportInput& in) {
  os << "<section id=\"curves\">\n<h2>Learning curves</h2>\n";
  if (in.curves.empty()) empty_note(os, "No learning curves.");
  for (size_t c = 0; c < in.curves.size(); ++c) {
    const ReportCurve& curve = in.curves[c];
    os << "<figure class=\"curve\">\n"
       << svg_element(curve.svg, "curves[" + std::to_string(c) + "].svg") << "\n<figcaption>"
       << esc(curve.metric) << "</figcaption>\n</figure>\n";
  }
  os << "</section>\n";
}

void graphs_section(std::ostringstream& os, const ReportInput& in) {
  os << "<section id=\"graphs\">\n<h2>Goal graphs</h2>\n";
  bool any = false;
  for (size_t r = 0; r < in.runs.size(); ++r) {
    const ReportRun& run = in.runs[r];
    if (run.graph_svg.empty()) continue;
    any = true;
    os << "<figure class=\"graph\">\n<h3>" << esc(run.name) << "</h3>\n"
       << svg_element(run.graph_svg, "runs[" + std::to_string(r) + "].graph_svg") << "\n";
    if (!run.graph_caption.empty())
      os << "<figcaption>" << esc(run.graph_caption) << "</figcaption>\n";
    os << "</figure>\n";
  }
  if (!any) empty_note(os, "No graph pictures.");
  os << "</section>\n";
}

std::string group_label(const CodebookUsage& u, size_t g) {
  return u.group.empty() ? "group " + std::to_string(g) : u.group;
}

// Pixels an 11 px sans-serif label takes at most: code points at 0.65 em, a conservative
// average advance for DejaVu Sans (rsvg-convert's sans-serif on Debian, wider than Arial).
int label_px(const std::string& s) {
  const auto chars = std::count_if(s.begin(), s.end(), [](char c) { return (c & 0xC0) != 0x80; });
  return static_cast<int>(std::ceil(static_cast<double>(chars) * 11 * 0.65));
}

// Horizontal bars, one per group: a grey track for the group's size, the used part in colour.
// The label column is as wide as the longest label needs: right-aligned labels ("group 3
// (perplexity 12.41)") wider than the column would run off the picture's left edge.
std::string codebook_svg(const std::vector<CodebookUsage>& codebook) {
  constexpr int kRow = 18, kBarW = 220, kTextW = 110, kTop = 4, kPad = 6;
  int max_used = 1, label_w = 96;
  for (size_t g = 0; g < codebook.size(); ++g) {
    max_used = std::max(max_used, codebook[g].used);
    label_w = std::max(label_w, kPad + label_px(group_label(codebook[g], g)) + kPad);
  }
  const int width = label_w + kBarW + kTextW,
            height = kTop * 2 + kRow * static_cast<int>(codebook.size());
  std::ostringstream os;
  os.imbue(std::locale::classic());
  os << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"codebook\" width=\"" << width
     << "\" height=\"" << height << "\" viewBox=\"0 0 " << width << " " << height
     << "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  for (size_t g = 0; g < codebook.size(); ++g) {
    const CodebookUsage& u = codebook[g];
    const int y = kTop + kRow * static_cast<int>(g);
    const double f =
        u.size > 0 ? static_cast<double>(u.used) / u.size : static_cast<double>(u.used) / max_used;
    const std::string text = u.size > 0 ? std::to_string(u.used) + " of " + std::to_string(u.size)
                                        : std::to_string(u.used) + " used";
    const std::string label = group_label(u, g);
    os << "<g class=\"bar\"><title>" << esc(label + ": " + text + " codes used")
       << "</title><text x=\"" << label_w - kPad << "\" y=\"" << y + 12
       << "\" text-anchor=\"end\">" << esc(label) << "</text><rect x=\""
       << label_w << "\" y=\"" << y + 3 << "\" width=\"" << kBarW
       << "\" height=\"12\" fill=\"#eeeeee\"/><rect class=\"used\" x=\"" << label_w << "\" y=\""
       << y + 3 << "\" width=\"" << px(kBarW * f) << "\" height=\"12\" fill=\"" << kBarColor
       << "\"/><text x=\"" << label_w + kBarW + 6 << "\" y=\"" << y + 12 << "\">" << esc(text)
       << "</text></g>\n";
  }
  os << "</svg>";
  return os.str();
}

void codebook_section(std::ostringstream& os, const ReportInput& in) {
  os << "<section id=\"codebook\">\n<h2>Codebook usage</h2>\n";
  bool any = false;
  os << "<div class=\"cards\">\n";
  for (const ReportRun& run : in.runs) {
    if (run.codebook.empty()) continue;
    any = true;
    int used = 0, size = 0;
    for (const CodebookUsage& u : run.codebook) {
      used += u.used;
      size += u.size;
    }
    os << "<figure class=\"codebook\">\n<h3>" << esc(run.name) << "</h3>\n"
       << codebook_svg(run.codebook) << "\n<figcaption>" << used << " codes used"
       << (size > 0 ? " of " + std::to_string(size) : "") << " over " << run.codebook.size()
       << (run.codebook.size() == 1 ? " group" : " groups") << "</figcaption>\n</figure>\n";
  }
  os << "</div>\n";
  if (!any) empty_note(os, "No codebook usage.");
  os << "</section>\n";
}

void configs_section(std::ostringstream& os, const ReportInput& in) {
  os << "<section id=\"configs\">\n<h2>Configs</h2>\n";
  bool any = false;
  for (const ReportRun& run : in.runs) {
    if (run.config_yaml.empty() && run.final_eval.is_null()) continue;
    any = true;
    os << "<h3>" << esc(run.name) << "</h3>\n";
    if (!run.config_yaml.empty())
      os << "<details><summary>config.yaml</summary><pre>" << esc(run.config_yaml)
         << "</pre></details>\n";
    if (!run.final_eval.is_null())
      os << "<details><summary>final_eval.json</summary><pre>"
         << esc(run.final_eval.dump(2, ' ', false, nlohmann::json::error_handler_t::replace))
         << "</pre></details>\n";
  }
  if (!any) empty_note(os, "No configs.");
  os << "</section>\n";
}

void media_section(std::ostringstream& os, const ReportInput& in) {
  if (in.images.empty() && in.videos.empty()) return;
  os << "<section id=\"media\">\n<h2>Frames and videos</h2>\n";
  for (size_t i = 0; i < in.images.size(); ++i) {
    const ReportMedia& m = in.images[i];
    const std::string mime = media_mime(m, "image", "images[" + std::to_string(i) + "]");
    os << "<figure class=\"image\">\n<img src=\"data:" << mime << ";base64," << base64(m.bytes)
       << "\" alt=\"" << esc(m.caption) << "\"/>\n";
    if (!m.caption.empty()) os << "<figcaption>" << esc(m.caption) << "</figcaption>\n";
    os << "</figure>\n";
  }
  for (size_t i = 0; i < in.videos.size(); ++i) {
    const ReportMedia& m = in.videos[i];
    const std::string mime = media_mime(m, "video", "videos[" + std::to_string(i) + "]");
    os << "<figure class=\"video\">\n<video controls=\"controls\" preload=\"metadata\" src=\"data:"
       << mime << ";base64," << base64(m.bytes) << "\">This browser cannot play " << esc(mime)
       << ".</video>\n";
    if (!m.caption.empty()) os << "<figcaption>" << esc(m.caption) << "</figcaption>\n";
    os << "</figure>\n";
  }
  os << "</section>\n";
}

}  // namespace

std::string base64(const std::string& bytes) {
  static const char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  const auto at = [&](size_t k) {
    return static_cast<unsigned>(static_cast<unsigned char>(bytes[k]));
  };
  for (; i + 3 <= bytes.size(); i += 3) {
    const unsigned v = at(i) << 16 | at(i + 1) << 8 | at(i + 2);
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  const size_t rest = bytes.size() - i;
  if (rest > 0) {
    const unsigned v = at(i) << 16 | (rest == 2 ? at(i + 1) << 8 : 0u);
    out += kAlphabet[v >> 18];
    out += kAlphabet[(v >> 12) & 63];
    out += rest == 2 ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

std::string report_html(const ReportInput& in) {
  check_input(in);
  const bool media = !in.images.empty() || !in.videos.empty();
  std::ostringstream os;
  os.imbue(std::locale::classic());  // integers too: no digit grouping from a global locale
  os << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n"
        "<meta charset=\"utf-8\"/>\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"/>\n<title>"
     << esc(in.title) << "</title>\n<style>" << kCss << "</style>\n</head>\n<body>\n<header>\n<h1>"
     << esc(in.title) << "</h1>\n";
  if (!in.note.empty()) os << "<p class=\"note\">" << esc(in.note) << "</p>\n";
  os << "<nav><a href=\"#summary\">summary</a><a href=\"#curves\">curves</a>"
        "<a href=\"#graphs\">graphs</a><a href=\"#codebook\">codebook</a>"
        "<a href=\"#configs\">configs</a>"
     << (media ? "<a href=\"#media\">media</a>" : "") << "</nav>\n</header>\n<main>\n";
  summary_section(os, in);
  curves_section(os, in);
  graphs_section(os, in);
  codebook_section(os, in);
  configs_section(os, in);
  media_section(os, in);
  os << "</main>\n</body>\n</html>\n";
  return os.str();
}

}  // namespace dgrl
