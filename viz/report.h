#pragma once
// One self-contained HTML page about a set of runs: a summary table, learning curves, graph
// pictures, codebook usage, the resolved configs and optional frames or videos. Everything is
// inline (CSS, SVG, media as base64 data: URIs), so the file can be mailed, archived next to the
// runs or opened on a machine without network, and shows the same thing years later. The page
// is polyglot HTML5/XHTML (every element closed, attributes quoted, text escaped), so XML tools
// can check it too. Collecting the inputs from run directories is the caller's job; this file
// only lays them out.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace dgrl {

// Codes of one code group of a run's codebook that the goal graph's nodes use.
struct CodebookUsage {
  std::string group;  // shown as the bar's label, e.g. "group 0"
  int used = 0;       // distinct codes in use, >= 0
  int size = 0;       // codes the group has (bars show used / size); 0: unknown, bars are then
                      // scaled to the run's largest `used`
};

struct ReportRun {
  std::string name;           // short label shown in every section (e.g. the directory's name)
  std::string dir;            // run directory, shown as text (a link would break when moved)
  std::string config_yaml;    // the resolved config.yaml; empty: not shown
  nlohmann::json final_eval;  // final_eval.json (EvalResult::to_json's object); null: the run did
                              // not finish, and its summary row says so
  std::string graph_svg;      // graph_to_svg picture, with the plan drawn in; empty: none.
                              // Inlined as is, so it must come from a trusted writer
  std::string graph_caption;  // text under the picture, e.g. the planned route; empty: none
  std::vector<CodebookUsage> codebook;  // one entry per code group; empty: none
};

// A learning-curve picture, e.g. plot_svg of one metric over all groups.
struct ReportCurve {
  std::string metric;  // heading, e.g. "eval/success_rate"
  std::string svg;     // a standalone SVG document, inlined as is (a trusted writer's output)
};

// An image or a video embedded as a data: URI.
struct ReportMedia {
  std::string caption;
  std::string bytes;  // the file's contents
  std::string mime;   // e.g. "image/png", "video/webm"; empty: "image/png" for images,
                      // "video/mp4" for videos
};

struct ReportInput {
  std::string title = "dgrl report";  // page title and heading
  std::string note;  // one line under the heading, e.g. the command that made the report
  std::vector<ReportRun> runs;
  std::vector<ReportCurve> curves;
  // A free table shown in the summary under the per-run table, e.g. success rates aggregated over
  // seeds: row 0 is the header, every row has as many cells as the header. Empty: none.
  std::vector<std::vector<std::string>> compare_table;
  std::vector<ReportMedia> images;  // e.g. rendered frames
  std::vector<ReportMedia> videos;  // e.g. evaluation episodes; large files make large pages
};

// The complete page. Sections, in order, with ids a test or a browser can look for:
//   <section id="summary">   one row per run: run, env, high level, protocol, success rate,
//                            mean steps (from final_eval; "-" where missing), then compare_table
//   <section id="curves">    the curve pictures
//   <section id="graphs">    each run's graph picture with its caption
//   <section id="codebook">  per run, codes used per group as a small inline SVG bar chart
//   <section id="configs">   per run, config.yaml and final_eval.json in collapsed <details><pre>
//   <section id="media">     images as <img>, videos as <video controls>; only if there are any
// A section with nothing to show says so. All text is escaped; no JavaScript, no external
// references (the only URLs are the SVG and XHTML namespace names). Throws dgrl::Error naming the
// field for an SVG that is not an SVG document, a final_eval that is neither an object nor null,
// a compare_table row whose cell count differs from the header's, bad codebook counts, and
// media without bytes or with a MIME type of the wrong kind.
std::string report_html(const ReportInput& in);

// RFC 4648 base64 (standard alphabet, '=' padding, no line breaks).
std::string base64(const std::string& bytes);

}  // namespace dgrl
