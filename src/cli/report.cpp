// dgrl report: resolved configs, curves, graph pictures with plans, codebook usage, the compare
// table and any rendered media of run directories, on one self-contained HTML page.
#include "viz/report.h"
#include "viz/stats.h"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "agent/trainer.h"
#include "commands.h"
#include "core/error.h"
#include "core/fs.h"
#include "viz/plot.h"

namespace dgrl::cli {
namespace {

std::string fmt2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

// RUN_DIR/media/*.png|*.mp4, in name order: put renders there to see them in the report, e.g.
// `dgrl render RUN_DIR --out RUN_DIR/media/eval.mp4` (dgrl render writes only where --out says).
void collect_media(const std::string& dir, const std::string& run, ReportInput* in) {
  const std::string media = dir + "/media";
  if (!std::filesystem::is_directory(media)) return;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(media)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& p : files) {
    const std::string ext = p.extension().string();
    if (ext == ".png")
      in->images.push_back({run + ": " + p.filename().string(), read_file(p.string()), ""});
    else if (ext == ".mp4")
      in->videos.push_back({run + ": " + p.filename().string(), read_file(p.string()), ""});
  }
}

// The caption names only the lines the picture has (graph_to_svg marks them by class). An
// episode can have a trajectory and no plan: EpisodeTrace keeps only the paths searches found,
// and on a young graph every search may fail. A 6k-step PointMaze-U run is one: its 500
// evaluation searches all failed (the planner's failures equal its searches), as the part of
// the graph around the start does not yet reach the goal's node, so its plans.jsonl holds no
// plan. No episode is traced for a graph without nodes.
std::string graph_caption(const std::string& svg, long long steps, int episode) {
  const bool plan = svg.find("<polyline class=\"plan\"") != std::string::npos;
  const bool trajectory = svg.find("<polyline class=\"trajectory\"") != std::string::npos;
  std::string text = "goal graph at step " + std::to_string(steps) + " over the maze";
  const std::string ep = "evaluation episode " + std::to_string(episode);
  if (plan)
    text += "; the pink line is the planner's first path in " + ep +
            (trajectory ? ", the dark line the agent's trajectory" : "");
  else if (trajectory)
    text += "; the dark line is the agent's trajectory in " + ep +
            ", in which the planner found no path to the goal (so no plan is drawn)";
  return text;
}

}  // namespace

int report(const ReportCommand& c) {
  if (c.out.empty()) throw Error("command line: dgrl report needs --out FILE.html");
  std::vector<RunGroup> groups = group_runs(c.run_dirs);
  ReportInput in;
  in.title = c.title;
  in.note = "dgrl report over " + std::to_string(c.run_dirs.size()) + " run directories";
  for (const auto& dir : c.run_dirs) {
    auto t = Trainer::open(dir);
    ReportRun r;
    r.name = std::filesystem::path(dir).filename().string();
    if (r.name.empty()) r.name = dir;
    r.dir = dir;
    r.config_yaml = read_file(dir + "/config.yaml");
    if (file_exists(dir + "/final_eval.json"))
      r.final_eval = nlohmann::json::parse(read_file(dir + "/final_eval.json"));
    r.graph_svg = graph_picture(*t, c.plan_episode, 0);
    r.graph_caption = graph_caption(r.graph_svg, t->steps(), c.plan_episode);
    VQStats vs = t->quantizer().stats();
    for (size_t k = 0; k < vs.used_codes.size(); ++k)
      r.codebook.push_back(
          {"group " + std::to_string(k) + " (perplexity " + fmt2(vs.perplexity[k]) + ")",
           vs.used_codes[k], t->quantizer().settings().codes});
    in.runs.push_back(std::move(r));
    collect_media(dir, in.runs.back().name, &in);
  }
  for (const char* metric : {"eval/success_rate", "rollout/success_rate", "graph/nodes",
                             "vq/perplexity", "train/critic_loss"})
    in.curves.push_back({metric, plot_groups_svg(groups, metric, metric)});
  // groups over seeds, as rliable reports them: mean and IQM with 95% percentile-bootstrap
  // intervals (inside [0, 1]), and how many seeds reached 0.8
  in.compare_table.push_back({"group", "seeds", "final success: mean [95% CI]", "IQM [95% CI]",
                              "seeds >= 0.8", "per seed"});
  for (const RunGroup& g : groups) {
    std::vector<double> v;
    for (const auto& d : g.dirs)
      if (file_exists(d + "/final_eval.json"))
        v.push_back(nlohmann::json::parse(read_file(d + "/final_eval.json"))
                        .at("success_rate")
                        .get<double>());
    const SeedStats st = seed_stats(v, 0.8);
    auto with_ci = [&](double x, double lo, double hi) {
      return v.empty() ? std::string("-")
                       : fmt2(x) + (v.size() >= 2 ? " [" + fmt2(lo) + ", " + fmt2(hi) + "]" : "");
    };
    std::string per;
    for (double x : v) per += (per.empty() ? "" : ", ") + fmt2(x);
    in.compare_table.push_back(
        {g.label, std::to_string(v.size()), with_ci(st.mean, st.mean_lo, st.mean_hi),
         with_ci(st.iqm, st.iqm_lo, st.iqm_hi),
         v.empty() ? "-" : std::to_string(st.at_least) + " of " + std::to_string(v.size()),
         per.empty() ? "-" : per});
  }
  write_file_atomic(c.out, report_html(in));
  std::printf("wrote %s (%zu runs, %zu groups, %zu images, %zu videos)\n", c.out.c_str(),
              in.runs.size(), groups.size(), in.images.size(), in.videos.size());
  return 0;
}

}  // namespace dgrl::cli
