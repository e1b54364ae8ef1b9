#pragma once
// The dgrl verbs that live outside main.cpp. Each returns the process exit code and throws
// dgrl::Error for bad input (main turns it into one line and exit code 2).
#include <string>
#include <vector>

namespace dgrl::cli {

struct GraphExportOptions {
  std::string run_dir;
  std::string format;      // json | dot | graphml | svg | png (png: the svg through rsvg-convert)
  std::string out;         // output file
  std::string checkpoint;  // checkpoint file name or step; empty: latest
  int plan_episode = -1;   // evaluation episode whose plan and trajectory are drawn (-1: none)
  int color_group = 0;     // code group that colours the nodes (svg/png)
};
int graph_export(const GraphExportOptions& o);

// Turns "12000" into "ckpt_000000012000.bin"; a file name is returned as it is.
std::string checkpoint_name(const std::string& step_or_name);

// Runs `cmd` through the shell; throws dgrl::Error naming `what` and the fix if it fails.
void run_tool(const std::string& cmd, const std::string& what, const std::string& fix);

}  // namespace dgrl::cli
