// dgrl plot, and the run grouping that plot, sweep and report share.
#include <algorithm>
#include <cstdio>
#include <map>

#include "agent/settings.h"
#include "commands.h"
#include "core/error.h"
#include "core/fs.h"
#include "viz/plot.h"

namespace dgrl::cli {

std::vector<RunGroup> group_runs(const std::vector<std::string>& run_dirs) {
  if (run_dirs.empty()) throw Error("command line: give at least one run directory");
  // key=value of every config key but the seed, per run
  std::vector<std::map<std::string, std::string>> values;
  for (const auto& d : run_dirs) {
    if (!file_exists(d + "/config.yaml"))
      throw Error(d + ": not a run directory (no config.yaml; create one with `dgrl train`)");
    RunConfig cfg = load_config(d + "/config.yaml", {});
    ConfigSchema s = make_schema(&cfg);
    std::map<std::string, std::string> v;
    for (const auto& k : s.keys())
      if (k != "seed") v[k] = s.get(k);
    values.push_back(std::move(v));
  }
  std::vector<RunGroup> groups;
  std::vector<size_t> first_of_group;
  for (size_t i = 0; i < run_dirs.size(); ++i) {
    size_t g = 0;
    while (g < groups.size() && values[first_of_group[g]] != values[i]) ++g;
    if (g == groups.size()) {
      groups.push_back({});
      first_of_group.push_back(i);
    }
    groups[g].dirs.push_back(run_dirs[i]);
  }
  // label: the keys that tell the groups apart (or env and high level for a single group)
  std::vector<std::string> differing;
  for (const auto& [k, v] : values[first_of_group[0]])
    for (size_t g = 1; g < groups.size(); ++g)
      if (values[first_of_group[g]].at(k) != v) {
        differing.push_back(k);
        break;
      }
  for (size_t g = 0; g < groups.size(); ++g) {
    const auto& v = values[first_of_group[g]];
    std::string label;
    if (differing.empty()) {
      label = v.at("env") + " " + v.at("high_level");
    } else {
      for (const auto& k : differing) label += (label.empty() ? "" : ", ") + k + "=" + v.at(k);
    }
    groups[g].label = label;
  }
  return groups;
}

std::string plot_groups_svg(const std::vector<RunGroup>& groups, const std::string& metric,
                            const std::string& title) {
  std::vector<CurveGroup> curves;
  for (const RunGroup& g : groups) {
    CurveGroup c;
    c.label = g.label;
    for (const auto& d : g.dirs)
      c.seeds.push_back(
          read_metric_csv(read_file(d + "/metrics.csv"), "step", metric, d + "/metrics.csv"));
    curves.push_back(std::move(c));
  }
  PlotOptions opt;
  opt.title = title;
  opt.y_label = metric;
  if (metric.find("success_rate") != std::string::npos) opt.y_range = std::array<double, 2>{0, 1};
  return plot_svg(curves, opt);
}

int plot(const PlotCommand& c) {
  if (c.out.empty()) throw Error("command line: dgrl plot needs --out FILE.svg|FILE.png");
  const bool png = c.out.size() > 4 && c.out.substr(c.out.size() - 4) == ".png";
  const bool svg = c.out.size() > 4 && c.out.substr(c.out.size() - 4) == ".svg";
  if (!png && !svg)
    throw Error("command line: --out must end in .svg or .png, got '" + c.out + "'");
  std::vector<RunGroup> groups = group_runs(c.run_dirs);
  std::string text = plot_groups_svg(groups, c.metric, c.title.empty() ? c.metric : c.title);
  if (svg) {
    write_file_atomic(c.out, text);
  } else {
    write_svg_as_png(c.out, text);
  }
  std::printf("wrote %s (%zu groups, %zu runs, metric %s)\n", c.out.c_str(), groups.size(),
              c.run_dirs.size(), c.metric.c_str());
  return 0;
}

}  // namespace dgrl::cli
