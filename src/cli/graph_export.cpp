// dgrl graph export: the goal graph of a run as JSON, DOT, GraphML, SVG (over the maze, with an
// evaluation episode's plan and trajectory) or PNG.
#include "viz/graph_export.h"

#include <cstdio>
#include <cstdlib>

#include "agent/trainer.h"
#include "commands.h"
#include "core/error.h"
#include "core/fs.h"
#include "viz/graph_dot.h"
#include "viz/graph_svg.h"

namespace dgrl::cli {

std::string checkpoint_name(const std::string& s) {
  if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return s;
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt_%012lld.bin", std::atoll(s.c_str()));
  return name;
}

void write_svg_as_png(const std::string& path, const std::string& svg) {
  // rsvg-convert writes a temporary next to path, renamed into place only when complete
  const std::string svg_tmp = path + ".svg.tmp", png_tmp = path + ".png.tmp";
  write_file_atomic(svg_tmp, svg);
  int rc = std::system(
      ("rsvg-convert -f png -o '" + png_tmp + "' '" + svg_tmp + "' >/dev/null 2>&1").c_str());
  std::remove(svg_tmp.c_str());
  if (rc != 0 || std::rename(png_tmp.c_str(), path.c_str()) != 0) {
    std::remove(png_tmp.c_str());
    throw Error(path + ": rsvg-convert (svg -> png) failed (exit " + std::to_string(rc) +
                "); install librsvg2-bin (scripts/install-deps.sh), or write an .svg");
  }
}

std::string graph_picture(Trainer& t, int plan_episode, int color_group, long long max_edges) {
  const GoalGraph& g = t.graph();
  SvgOptions opt;
  opt.color_group = color_group;
  opt.max_edges = max_edges;
  // the picture's second line gives the node and edge counts
  opt.title = t.config().env + " at step " + std::to_string(t.steps()) + ", colour: code group " +
              std::to_string(color_group);
  if (plan_episode >= 0 && g.num_nodes() > 0) {
    std::vector<EpisodeTrace> traces;
    t.evaluate(high_level_name(HighLevelKind::kGraph), plan_episode + 1, &traces);
    const EpisodeTrace& tr = traces.back();
    if (!tr.plans.empty()) opt.plan = tr.plans.front();
    if (tr.start.size() >= 2) {
      opt.start = std::array<double, 2>{tr.start[0], tr.start[1]};
      opt.trajectory.push_back({tr.start[0], tr.start[1]});
    }
    if (tr.goal.size() >= 2) opt.goal = std::array<double, 2>{tr.goal[0], tr.goal[1]};
    for (const Vec& a : tr.achieved)
      if (a.size() >= 2) opt.trajectory.push_back({a[0], a[1]});
    opt.title += "; eval episode " + std::to_string(plan_episode) + ": " +
                 (tr.success ? "success" : "failure") + " in " +
                 std::to_string(tr.achieved.size()) + " steps (first of " +
                 std::to_string(tr.plans.size()) + " plans)";
  }
  opt.features = t.env().map_features();
  return graph_to_svg(g, t.env().maze(), opt);
}

int graph_export(const GraphExportOptions& o) {
  const char* formats[] = {"json", "dot", "graphml", "svg", "png"};
  bool known = false;
  for (const char* f : formats) known = known || o.format == f;
  if (!known)
    throw Error("command line: --format '" + o.format + "' is unknown (valid: json, dot, " +
                "graphml, svg, png)");
  if (o.out.empty()) throw Error("command line: dgrl graph export needs --out FILE");
  if (o.max_edges < 0) throw Error("command line: --max-edges must be >= 0 (0: all edges)");
  auto t = Trainer::open(o.run_dir, checkpoint_name(o.checkpoint));
  const GoalGraph& g = t->graph();
  std::string text;
  if (o.format == "json") {
    text = g.to_json();
  } else if (o.format == "dot") {
    text = graph_to_dot(g);
  } else if (o.format == "graphml") {
    text = graph_to_graphml(g);
  } else {
    text = graph_picture(*t, o.plan_episode, o.color_group, o.max_edges);
  }
  if (o.format != "png") {
    write_file_atomic(o.out, text);
  } else {
    write_svg_as_png(o.out, text);
  }
  std::printf("wrote %s (%s, %d nodes, %d edges)\n", o.out.c_str(), o.format.c_str(), g.num_nodes(),
              g.num_edges());
  return 0;
}

}  // namespace dgrl::cli
