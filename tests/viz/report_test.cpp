#include "viz/report.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_util.h"
#include "viz/plot.h"

namespace dgrl {
namespace {

// The text between `<section id="ID">` and its `</section>` ("" if there is none).
std::string section(const std::string& html, const std::string& id) {
  const size_t at = html.find("<section id=\"" + id + "\">");
  if (at == std::string::npos) return "";
  return html.substr(at, html.find("</section>", at) - at);
}

// XML well-formedness basics: every start tag is closed in order (or closes itself), attribute
// values are quoted, and '&' only starts an entity. Returns "" or what is wrong.
std::string check_xml(const std::string& doc) {
  std::vector<std::string> open;
  size_t i = 0;
  while (i < doc.size()) {
    const char c = doc[i];
    if (c == '&') {
      const size_t semi = doc.find(';', i);
      const std::string ent = semi == std::string::npos ? "" : doc.substr(i, semi - i + 1);
      if (ent != "&amp;" && ent != "&lt;" && ent != "&gt;" && ent != "&quot;" && ent != "&apos;")
        return "bad entity at " + std::to_string(i);
      i = semi + 1;
      continue;
    }
    if (c != '<') {
      ++i;
      continue;
    }
    if (doc.compare(i, 4, "<!--") == 0) {
      i = doc.find("-->", i) + 3;
      continue;
    }
    if (doc.compare(i, 2, "<!") == 0) {  // the doctype
      i = doc.find('>', i) + 1;
      continue;
    }
    size_t end = i + 1;
    char quote = 0;
    for (; end < doc.size(); ++end) {
      if (quote) {
        if (doc[end] == quote) quote = 0;
        if (doc[end] == '<') return "'<' in an attribute at " + std::to_string(end);
      } else if (doc[end] == '"' || doc[end] == '\'') {
        quote = doc[end];
      } else if (doc[end] == '>') {
        break;
      }
    }
    if (end >= doc.size()) return "unterminated tag at " + std::to_string(i);
    const std::string tag = doc.substr(i + 1, end - i - 1);
    const bool closing = tag[0] == '/', self = tag.back() == '/';
    const std::string name = tag.substr(closing, tag.find_first_of(" \t\n/", closing) - closing);
    if (closing) {
      if (open.empty() || open.back() != name)
        return "</" + name + "> closes <" + (open.empty() ? "" : open.back()) + ">";
      open.pop_back();
    } else if (!self) {
      open.push_back(name);
    }
    i = end + 1;
  }
  return open.empty() ? "" : "<" + open.back() + "> is not closed";
}

const char* const kSvg =
    "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\" "
    "height=\"10\"><circle class=\"node\" cx=\"5\" cy=\"5\" r=\"2\"/></svg>\n";

ReportInput sample() {
  ReportInput in;
  in.title = "U-maze <ablation> & friends";
  in.note = "dgrl report runs/*";
  ReportRun a;
  a.name = "graph-vq <seed 0>";
  a.dir = "runs/a&b";
  a.config_yaml = "env: point-u\n# a <comment> & 'quotes'\nseed: 0\n";
  a.final_eval = {{"env", "point-u"},     {"high_level", "graph"}, {"protocol", "far-goal"},
                  {"episodes", 50},       {"success_rate", 0.84},  {"mean_steps", 123.456},
                  {"note", "<b>bold</b>"}};
  a.graph_svg = kSvg;
  a.graph_caption = "plan: (0, 1) -> (1, 1)";
  a.codebook = {{"group 0", 12, 16}, {"group 1", 3, 16}};
  ReportRun b;
  b.name = "flat";
  b.dir = "runs/flat";
  in.runs = {a, b};
  PlotOptions po;
  po.y_range = {{0, 1}};
  in.curves = {{"eval/success_rate", plot_svg({{"graph", {{{0, 1000}, {0, 0.5}}}}}, po)}};
  in.compare_table = {{"config", "seeds", "success"}, {"graph <vq>", "5", "0.81"}};
  return in;
}

TEST(Base64, Rfc4648Vectors) {
  EXPECT_EQ(base64(""), "");
  EXPECT_EQ(base64("f"), "Zg==");
  EXPECT_EQ(base64("fo"), "Zm8=");
  EXPECT_EQ(base64("foo"), "Zm9v");
  EXPECT_EQ(base64("foob"), "Zm9vYg==");
  EXPECT_EQ(base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(base64("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64(std::string("\x00\xff\xfe\x80", 4)), "AP/+gA==");
  EXPECT_EQ(base64("\x89PNG\r\n\x1a\n"), "iVBORw0KGgo=");
}

TEST(Report, SectionsInOrder) {
  ReportInput in = sample();
  const std::string html = report_html(in);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\"", 0), 0u);
  EXPECT_NE(html.find("<meta charset=\"utf-8\"/>"), std::string::npos);
  size_t prev = 0;
  for (const char* id : {"summary", "curves", "graphs", "codebook", "configs"}) {
    const size_t at = html.find(std::string("<section id=\"") + id + "\">");
    ASSERT_NE(at, std::string::npos) << id;
    EXPECT_GT(at, prev) << id;
    prev = at;
  }
  EXPECT_EQ(html.find("id=\"media\""), std::string::npos);  // no media given
  EXPECT_EQ(html.find("href=\"#media\""), std::string::npos);
  EXPECT_EQ(check_xml(html), "");
  EXPECT_EQ(html.find("<script"), std::string::npos);
}

TEST(Report, SummaryTable) {
  const std::string s = section(report_html(sample()), "summary");
  EXPECT_NE(s.find("<th>run</th><th>env</th><th>high level</th><th>protocol</th>"
                   "<th>success rate</th><th>mean steps</th>"),
            std::string::npos);
  EXPECT_NE(s.find("<td>point-u</td><td>graph</td><td>far-goal</td><td class=\"num\">0.840</td>"
                   "<td class=\"num\">123.5</td>"),
            std::string::npos)
      << s;
  // the unfinished run says so
  EXPECT_NE(s.find("<tr class=\"unfinished\"><td>flat"), std::string::npos);
  EXPECT_NE(s.find("not finished"), std::string::npos);
  // compare table, escaped, numbers right-aligned
  EXPECT_NE(s.find("<th>config</th><th>seeds</th><th>success</th>"), std::string::npos);
  EXPECT_NE(s.find("<td>graph &lt;vq&gt;</td><td class=\"num\">5</td>"), std::string::npos);
}

TEST(Report, EscapesAllText) {
  const std::string html = report_html(sample());
  EXPECT_NE(html.find("<title>U-maze &lt;ablation&gt; &amp; friends</title>"), std::string::npos);
  EXPECT_NE(html.find("<h1>U-maze &lt;ablation&gt; &amp; friends</h1>"), std::string::npos);
  EXPECT_NE(html.find("graph-vq &lt;seed 0&gt;"), std::string::npos);
  EXPECT_NE(html.find("<code>runs/a&amp;b</code>"), std::string::npos);
  EXPECT_NE(html.find("# a &lt;comment&gt; &amp; &apos;quotes&apos;"), std::string::npos);
  EXPECT_NE(html.find("plan: (0, 1) -&gt; (1, 1)"), std::string::npos);
  // final_eval.json in configs, with its own strings escaped
  EXPECT_NE(section(html, "configs").find("&quot;note&quot;: &quot;&lt;b&gt;bold&lt;/b&gt;&quot;"),
            std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_EQ(html.find("<seed"), std::string::npos);
}

TEST(Report, InlinesSvgAndCharts) {
  const std::string html = report_html(sample());
  const std::string graphs = section(html, "graphs");
  // the XML declaration is dropped, the element kept
  EXPECT_EQ(html.find("<?xml"), std::string::npos);
  EXPECT_NE(graphs.find("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10\""),
            std::string::npos);
  EXPECT_NE(graphs.find("<circle class=\"node\""), std::string::npos);
  EXPECT_EQ(count(graphs, "<figure"), 1);  // the run without a picture is left out
  EXPECT_NE(section(html, "curves").find("class=\"mean\""), std::string::npos);
  EXPECT_NE(section(html, "curves").find("<figcaption>eval/success_rate</figcaption>"),
            std::string::npos);
  const std::string codebook = section(html, "codebook");
  EXPECT_EQ(count(codebook, "<g class=\"bar\">"), 2);
  EXPECT_NE(codebook.find("group 0: 12 of 16 codes used"), std::string::npos);
  EXPECT_NE(codebook.find("width=\"165\""), std::string::npos);  // 220 px * 12 / 16
  EXPECT_NE(codebook.find("15 codes used of 32 over 2 groups"), std::string::npos);
  const std::string configs = section(html, "configs");
  EXPECT_EQ(count(configs, "<details>"), 2);  // run a: config and final_eval; run b: none
  EXPECT_NE(configs.find("<summary>config.yaml</summary><pre>env: point-u\n"), std::string::npos);
}

TEST(Report, CodebookLabelsFitTheirColumn) {
  // the CLI's labels: right-aligned, so a column narrower than the text cuts it at the left
  ReportInput in = sample();
  in.runs[0].codebook = {{"group 0 (perplexity 12.34)", 12, 16},
                         {"group 11 (perplexity 101.50)", 3, 16}};
  const std::string codebook = section(report_html(in), "codebook");
  for (const std::string& label :
       {std::string("group 0 (perplexity 12.34)"), std::string("group 11 (perplexity 101.50)")}) {
    const size_t end = codebook.find(">" + label + "</text>");
    ASSERT_NE(end, std::string::npos) << codebook;
    const size_t open = codebook.rfind("<text x=\"", end);
    const double right = std::stod(codebook.substr(open + 9));
    // 0.65 em per character at 11 px is wider than DejaVu Sans (rsvg-convert's sans-serif)
    EXPECT_GE(right - label.size() * 11 * 0.65, 0) << label;
    // the bars start right of the labels
    const size_t bar = codebook.find("<rect x=\"", end);
    EXPECT_GT(std::stod(codebook.substr(bar + 9)), right) << label;
  }
  // short labels keep the narrow column: the bar of 12 of 16 is still 165 px
  EXPECT_NE(section(report_html(sample()), "codebook").find("<rect x=\"96\""), std::string::npos);
}

TEST(Report, MediaAsDataUris) {
  ReportInput in = sample();
  in.images = {{"frame <0>", "\x89PNG\r\n\x1a\n", ""}, {"a jpeg", "\xff\xd8\xff", "image/jpeg"}};
  in.videos = {{"episode 3", "foobar", ""}};
  const std::string html = report_html(in);
  const std::string media = section(html, "media");
  ASSERT_FALSE(media.empty());
  EXPECT_NE(html.find("href=\"#media\""), std::string::npos);
  EXPECT_NE(media.find("<img src=\"data:image/png;base64,iVBORw0KGgo=\" alt=\"frame &lt;0&gt;\"/>"),
            std::string::npos);
  EXPECT_NE(media.find("src=\"data:image/jpeg;base64,/9j/\""), std::string::npos);
  EXPECT_NE(media.find("<video controls=\"controls\" preload=\"metadata\" "
                       "src=\"data:video/mp4;base64,Zm9vYmFy\">"),
            std::string::npos);
  EXPECT_NE(media.find("<figcaption>episode 3</figcaption>"), std::string::npos);
  EXPECT_EQ(check_xml(html), "");
}

TEST(Report, NoExternalReferences) {
  ReportInput in = sample();
  in.images = {{"f", "abc", ""}};
  std::string html = report_html(in);
  // the namespace names are identifiers, not fetched; anything else would need the network
  for (const std::string ns : {"http://www.w3.org/2000/svg", "http://www.w3.org/1999/xhtml"}) {
    for (size_t at = html.find(ns); at != std::string::npos; at = html.find(ns))
      html.erase(at, ns.size());
  }
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src=\"//"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  EXPECT_EQ(html.find("url("), html.find("url(#dgrl-plot-clip-"));  // only local fragment refs
}

TEST(Report, EmptyInputStillWellFormed) {
  const std::string html = report_html({});
  for (const char* id : {"summary", "curves", "graphs", "codebook", "configs"})
    EXPECT_NE(section(html, id).find("class=\"empty\""), std::string::npos) << id;
  EXPECT_NE(html.find("<title>dgrl report</title>"), std::string::npos);
  EXPECT_EQ(check_xml(html), "");
}

TEST(Report, Errors) {
  ReportInput in = sample();
  in.runs[1].graph_svg = "<html>no</html>";
  std::string e = error_of([&] { report_html(in); });
  EXPECT_NE(e.find("runs[1] (\"flat\").graph_svg is not an SVG document"), std::string::npos) << e;

  in = sample();
  in.curves[0].svg = "";
  e = error_of([&] { report_html(in); });
  EXPECT_NE(e.find("curves[0] (\"eval/success_rate\").svg is not an SVG"), std::string::npos) << e;

  in = sample();
  in.runs[0].final_eval = nlohmann::json::array({1, 2});
  e = error_of([&] { report_html(in); });
  EXPECT_NE(e.find("runs[0] (\"graph-vq <seed 0>\").final_eval must be a JSON object"),
            std::string::npos)
      << e;

  in = sample();
  in.compare_table.push_back({"x", "1"});
  e = error_of([&] { report_html(in); });
  EXPECT_NE(e.find("compare_table row 2 has 2 cells and the header 3"), std::string::npos) << e;

  in = sample();
  in.runs[0].codebook[1].used = 17;
  e = error_of([&] { report_html(in); });
  EXPECT_NE(e.find("codebook[1] has used 17 and size 16"), std::string::npos) << e;

  in = sample();
  in.images = {{"x", "abc", "video/mp4"}};
  e = error_of([&] { report_html(in); });
  EXPECT_NE(e.find("images[0].mime \"video/mp4\" is not an image MIME type"), std::string::npos)
      << e;

  in = sample();
  in.videos = {{"x", "", ""}};
  e = error_of([&] { report_html(in); });
  EXPECT_NE(e.find("videos[0] has no bytes"), std::string::npos) << e;

  in = sample();
  in.images = {{"x", "abc", "image/png\" onload=\"x"}};
  EXPECT_NE(error_of([&] { report_html(in); }).find("is not an image MIME type"),
            std::string::npos);
}

}  // namespace
}  // namespace dgrl
