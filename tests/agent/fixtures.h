#pragma once
// What the agent tests share: tiny run configs that train in seconds, run directories in the
// temp dir, runs started and resumed as `dgrl train` does (with the TensorBoard writer), and
// readers of a run's metrics.csv and TensorBoard file.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "agent/trainer.h"
#include "cli/commands.h"
#include "core/fs.h"
#include "viz/tensorboard.h"

namespace dgrl {

namespace fs = std::filesystem;

// A run directory that does not exist yet: TMP/<prefix><name>
inline std::string fresh_dir(const std::string& name, const std::string& prefix = "dgrl_test_") {
  std::string d = (fs::temp_directory_path() / (prefix + name)).string();
  fs::remove_all(d);
  return d;
}

inline RunConfig tiny_config() {
  RunConfig c;
  c.env = "pointmaze-u";
  c.seed = 7;
  c.high_level = HighLevelKind::kGraph;
  c.train.total_steps = 1200;
  c.train.warmup_steps = 300;
  c.train.eval_interval = 400;
  c.train.eval_episodes = 2;
  c.train.final_eval_episodes = 3;
  c.train.checkpoint_interval = 400;
  c.train.graph_interval = 300;
  c.low.actor_critic.hidden = {32, 32};
  c.low.actor_critic.batch_size = 32;
  c.low.vq.hidden = {16};
  c.low.vq.codes = 8;
  c.planner.min_nodes = 2;
  c.replay.capacity = 20000;
  return c;
}

inline RunConfig tiny_learned_config() {
  RunConfig c = tiny_config();
  c.high_level = HighLevelKind::kLearned;
  c.hrac.k = 5;
  c.hrac.scale = 4;
  c.hrac.hidden = {32, 32};
  c.hrac.batch_size = 16;
  c.hrac.adj_hidden = 16;
  c.hrac.adj_epochs = 2;
  c.hrac.adj_pairs_per_epoch = 256;
  c.hrac.adj_interval = 500;
  c.hrac.correction_samples = 4;
  // as configs/*hrac.yaml: the controller learns to reach the manager's subgoals, without HER
  c.replay.goal_source = GoalSource::kSubgoal;
  c.replay.her_strategy = HerStrategy::kNone;
  return c;
}

// A new run as `dgrl train` starts it: with its TensorBoard writer plugged in.
inline std::unique_ptr<Trainer> start_run(const RunConfig& c, const std::string& dir) {
  auto t = std::make_unique<Trainer>(c, dir);
  t->add_writer(std::make_unique<cli::TensorBoardWriter>());
  return t;
}

// ... and as `dgrl train --resume` continues it.
inline std::unique_ptr<Trainer> resume_run(const std::string& dir, long long total_steps = 0) {
  auto t = Trainer::resume(dir, total_steps);
  t->add_writer(std::make_unique<cli::TensorBoardWriter>());
  return t;
}

// metrics.csv without the wall-clock columns
inline std::vector<std::string> learning_rows(const std::string& dir) {
  std::istringstream in(read_file(dir + "/metrics.csv"));
  std::string line;
  std::vector<std::string> rows, header;
  while (std::getline(in, line)) {
    std::string kept;
    std::istringstream cells(line);
    std::string cell;
    for (size_t i = 0; std::getline(cells, cell, ','); ++i) {
      if (rows.empty()) header.push_back(cell);
      if (i >= header.size() || header[i].rfind("time/", 0) != 0) kept += cell + ",";
    }
    rows.push_back(kept);
  }
  return rows;
}

// The TensorBoard scalars of a run without the time/ tags: one "step: tag=value ..." per event.
inline std::vector<std::string> tensorboard_rows(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir + "/tb")) files.push_back(e.path().string());
  EXPECT_EQ(files.size(), 1u);
  std::vector<std::string> rows;
  long long last_step = -1;
  for (const ScalarEvent& ev : read_scalar_events(files.at(0))) {
    if (ev.tag.rfind("time/", 0) == 0) continue;
    if (ev.step != last_step) rows.push_back(std::to_string(ev.step) + ":");
    last_step = ev.step;
    rows.back() += " " + ev.tag + "=" + std::to_string(ev.simple_value);
  }
  return rows;
}

// The last metrics.csv row by column name.
inline std::map<std::string, double> last_metrics(const std::string& dir) {
  std::istringstream in(read_file(dir + "/metrics.csv"));
  std::string header, line, last;
  std::getline(in, header);
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::map<std::string, double> out;
  std::istringstream h(header), v(last);
  std::string name, cell;
  while (std::getline(h, name, ',') && std::getline(v, cell, ',')) out[name] = std::stod(cell);
  return out;
}

// Number of metrics rows (without the header) and whether their steps strictly increase.
inline std::pair<int, bool> metric_steps(const std::string& dir) {
  std::istringstream in(read_file(dir + "/metrics.csv"));
  std::string line;
  std::getline(in, line);
  int rows = 0;
  long long last = -1;
  bool increasing = true;
  while (std::getline(in, line)) {
    long long s = std::atoll(line.c_str());
    increasing = increasing && s > last;
    last = s;
    ++rows;
  }
  return {rows, increasing};
}

// The total size of a directory's checkpoint files.
inline uintmax_t checkpoint_bytes(const std::string& dir) {
  uintmax_t n = 0;
  for (const auto& e : fs::directory_iterator(dir + "/checkpoints"))
    if (e.path().extension() == ".bin") n += fs::file_size(e.path());
  return n;
}

}  // namespace dgrl
