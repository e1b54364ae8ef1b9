// The dgrl executable end to end: train -> eval -> graph stats on a tiny real run, resume, and the
// one-line error with exit code 2 for bad input.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "core/build_info.h"
#include "core/fs.h"
#include "test_util.h"

namespace {

namespace fs = std::filesystem;

struct Result {
  int code;
  std::string out;  // stdout and stderr
};

std::string dgrl_exe() { return std::string(DGRL_BINARY_DIR) + "/bin/dgrl"; }

// A shell command line, with stderr folded into stdout.
Result run_shell(const std::string& cmd) {
  Result r{0, ""};
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

Result run(const std::string& args) { return run_shell(dgrl_exe() + " " + args + " 2>&1"); }

std::string tiny_overrides() {
  return "total_steps=900 train.warmup_steps=300 train.eval_interval=300 train.eval_episodes=2 "
         "train.final_eval_episodes=2 train.checkpoint_interval=300 train.graph_interval=300 "
         "low.actor_critic.hidden=32,32 low.actor_critic.batch_size=32 low.vq.hidden=16 "
         "low.vq.codes=8 "
         "planner.min_nodes=2 replay.capacity=20000";
}

std::string config() { return std::string(DGRL_SOURCE_DIR) + "/configs/pointmaze_u.yaml"; }

TEST(Cli, TrainEvalGraphStats) {
  std::string dir = (fs::temp_directory_path() / "dgrl_cli_run").string();
  fs::remove_all(dir);
  Result t = run("train " + config() + " " + tiny_overrides() + " --out " + dir);
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_NE(t.out.find("success_rate"), std::string::npos);
  EXPECT_NE(t.out.find("run_dir " + dir), std::string::npos);

  Result e = run("eval " + dir + " --episodes 3 --high-level none --json");
  ASSERT_EQ(e.code, 0) << e.out;
  auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["episodes"], 3);
  EXPECT_EQ(j["high_level"], "none");
  EXPECT_TRUE(j.contains("success_rate") && j.contains("mean_steps"));

  Result g = run("graph stats " + dir + " --json");
  ASSERT_EQ(g.code, 0) << g.out;
  auto s = nlohmann::json::parse(g.out);
  EXPECT_GT(s["nodes"].get<int>(), 1);
  EXPECT_LE(s["usable_edges"].get<int>(), s["edges"].get<int>());
  EXPECT_GE(s["components"].get<int>(), 1);
  EXPECT_EQ(s["codebook"]["used_codes"].size(), 2u);
  // --goal: the code the goal quantizes to and the prototype the low level sees instead of it
  Result gg = run("graph stats " + dir + " --goal 0,8 --json");
  ASSERT_EQ(gg.code, 0) << gg.out;
  auto q = nlohmann::json::parse(gg.out)["goal"];
  EXPECT_EQ(q["code"].size(), 2u);
  ASSERT_EQ(q["prototype"].size(), 2u);
  const double dx = q["prototype"][0].get<double>(), dy = q["prototype"][1].get<double>() - 8;
  EXPECT_NEAR(q["distance"].get<double>(), std::sqrt(dx * dx + dy * dy), 1e-9);
  Result bad_goal = run("graph stats " + dir + " --goal 1,2,3");
  EXPECT_EQ(bad_goal.code, 2);
  EXPECT_NE(bad_goal.out.find("3 values for a 2-d goal"), std::string::npos) << bad_goal.out;
  // --goal-grid: the decoding error over the maze's free space; its worst point decodes as far
  // off when asked for alone
  Result gr = run("graph stats " + dir + " --goal-grid 0.5 --json");
  ASSERT_EQ(gr.code, 0) << gr.out;
  auto grid = nlohmann::json::parse(gr.out)["goal_grid"];
  EXPECT_EQ(grid["space"], "maze free space");
  const int points = grid["points"].get<int>();
  EXPECT_GT(points, 10);
  EXPECT_GE(grid["distinct_codes"].get<int>(), 1);
  EXPECT_LE(grid["distinct_codes"].get<int>(), std::min(points, 8 * 8));
  EXPECT_LE(grid["median"].get<double>(), grid["p90"].get<double>());
  EXPECT_LE(grid["p90"].get<double>(), grid["max"].get<double>());
  EXPECT_LE(grid["mean"].get<double>(), grid["max"].get<double>());
  const std::string at = std::to_string(grid["max_at"][0].get<double>()) + "," +
                         std::to_string(grid["max_at"][1].get<double>());
  Result worst = run("graph stats " + dir + " --goal " + at + " --json");
  ASSERT_EQ(worst.code, 0) << worst.out;
  EXPECT_NEAR(nlohmann::json::parse(worst.out)["goal"]["distance"].get<double>(),
              grid["max"].get<double>(), 1e-5);
  Result bad_grid = run("graph stats " + dir + " --goal-grid -1");
  EXPECT_EQ(bad_grid.code, 2);
  EXPECT_NE(bad_grid.out.find("--goal-grid: spacing must be a positive"), std::string::npos)
      << bad_grid.out;

  // bench plan on the run's own graph: the planner's SearchIndex agrees with search() (the command
  // fails otherwise) and the row names the file
  Result bp = run("bench plan --env pointmaze-u --nodes 20 --queries 5 --graph " + dir +
                  "/graph.json --json");
  ASSERT_EQ(bp.code, 0) << bp.out;
  auto rows = nlohmann::json::parse(bp.out)["search"];
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[1]["graph"], dir + "/graph.json");
  EXPECT_EQ(rows[1]["nodes"].get<int>(), s["nodes"].get<int>());
  EXPECT_GE(rows[1]["index_astar_ms"].get<double>(), 0);
  Result bad_graph = run("bench plan --env pointmaze-u --nodes 20 --graph " + dir + "/nosuch.json");
  EXPECT_EQ(bad_graph.code, 2);
  EXPECT_NE(bad_graph.out.find("nosuch.json: cannot read"), std::string::npos) << bad_graph.out;

  // extending the finished run continues from its last checkpoint
  Result r = run("train --resume " + dir + " total_steps=1200");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("resuming " + dir + " at step 900"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("steps 1200"), std::string::npos) << r.out;
}

// dgrl graph codes on a tiny DGRL pixel run: every free cell of visual-loop has a code tuple of
// the run's groups, each group's shares of the row and column lie in [0, 1], and a run without
// codes (a point maze) is a one-line error.
TEST(Cli, GraphCodesShowsEachCellsCodeOfAPixelRun) {
  const std::string dir = (fs::temp_directory_path() / "dgrl_cli_codes").string();
  fs::remove_all(dir);
  Result t = run("train " + std::string(DGRL_SOURCE_DIR) +
                 "/configs/visual_maze_dgrl_dqn.yaml env=visual-loop total_steps=400 "
                 "train.warmup_steps=200 train.eval_interval=400 train.eval_episodes=3 "
                 "train.final_eval_episodes=3 train.checkpoint_interval=400 "
                 "low.dim.pretrain_updates=10 low.actor_critic.batch_size=16 low.vq.groups=2 "
                 "replay.capacity=2000 --out " +
                 dir);
  ASSERT_EQ(t.code, 0) << t.out;
  Result c = run("graph codes " + dir + " --json");
  ASSERT_EQ(c.code, 0) << c.out;
  auto j = nlohmann::json::parse(c.out);
  EXPECT_EQ(j["source"], "pixel_dqn bottleneck");
  EXPECT_EQ(j["free_cells"], 20);  // the ring around visual-loop's 4 x 4 block
  EXPECT_GE(j["distinct_codes"].get<int>(), 1);
  EXPECT_LE(j["distinct_codes"].get<int>(), 20);
  ASSERT_EQ(j["groups"].size(), 2u);
  for (const auto& g : j["groups"]) {
    EXPECT_GE(g["nmi_row"].get<double>(), 0);
    EXPECT_LE(g["nmi_row"].get<double>(), 1 + 1e-9);
  }
  ASSERT_EQ(j["codes"].size(), 6u);
  EXPECT_TRUE(j["codes"][2][2].is_null());  // a wall of the block
  EXPECT_EQ(j["codes"][0][0].size(), 2u);
  Result text = run("graph codes " + dir);
  EXPECT_NE(text.out.find("group 1:"), std::string::npos) << text.out;
  // the goal-DQN without the bottleneck has no codes: one line, exit code 2
  const std::string plain = dir + "_plain";
  fs::remove_all(plain);
  Result tp = run("train " + std::string(DGRL_SOURCE_DIR) +
                  "/configs/visual_maze_dqn.yaml env=visual-loop total_steps=300 "
                  "train.warmup_steps=200 train.eval_interval=300 train.eval_episodes=3 "
                  "train.final_eval_episodes=3 low.dim.pretrain_updates=10 "
                  "low.actor_critic.batch_size=16 replay.capacity=2000 --out " +
                  plain);
  ASSERT_EQ(tp.code, 0) << tp.out;
  Result bad = run("graph codes " + plain);
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("no bottleneck"), std::string::npos) << bad.out;
  EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 1) << bad.out;
}

// graph stats --goal-grid on a point maze says which goal coordinate each code group follows, and
// under a protocol with held-out goals (pointmaze-u holdout: the G cell) what codes those goals
// get: one a trained region has too, a new tuple of trained group codes, or a code of their own.
TEST(Cli, GoalGridSaysWhatEachGroupFollowsAndWhatHeldOutGoalsGet) {
  const std::string dir = (fs::temp_directory_path() / "dgrl_cli_holdout").string();
  fs::remove_all(dir);
  Result t = run("train " + config() + " env_protocol=holdout " + tiny_overrides() + " --out " +
                 dir);
  ASSERT_EQ(t.code, 0) << t.out;
  Result r = run("graph stats " + dir + " --goal-grid 0.5 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto grid = nlohmann::json::parse(r.out)["goal_grid"];
  ASSERT_EQ(grid["groups"].size(), 2u);
  for (const auto& g : grid["groups"]) {
    EXPECT_LE(g["codes_used"].get<int>(), 8);
    for (const char* f : {"nmi_x", "nmi_y"}) {
      EXPECT_GE(g[f].get<double>(), 0) << f;
      EXPECT_LE(g[f].get<double>(), 1 + 1e-9) << f;
    }
  }
  const auto& h = grid["held_out"];
  EXPECT_EQ(h["points"], 64);  // the 4 m x 4 m cell at spacing 0.5
  EXPECT_EQ(h["shared_with_outside"].get<int>() + h["composed_from_outside_codes"].get<int>() +
                h["with_codes_only_inside"].get<int>(),
            64);
  EXPECT_LE(h["distinct_codes"].get<int>(), 64);
  EXPECT_GE(h["mean_decoding_distance"].get<double>(), 0);
  EXPECT_GT(h["mean_decoding_distance_outside"].get<double>(), 0);
  Result text = run("graph stats " + dir + " --goal-grid 0.5");
  EXPECT_NE(text.out.find("held-out goals: 64 grid points"), std::string::npos) << text.out;
}

TEST(Cli, BadInputGetsOneLineAndExitCode2) {
  std::string dir = (fs::temp_directory_path() / "dgrl_cli_bad").string();
  fs::remove_all(dir);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"train " + config() + " nosuch.key=1 --out " + dir, "unknown key 'nosuch.key'"},
      {"train " + config() + " low.actor_critic.gamma=abc --out " + dir, "low.actor_critic.gamma"},
      {"train " + config() + " high_level=bogus --out " + dir,
       "one of {graph, learned, none, ris}"},
      {"train /nonexistent.yaml --out " + dir, "/nonexistent.yaml: cannot read"},
      {"train " + config() + " env=antmaze-nope --out " + dir, "unknown env 'antmaze-nope'"},
      {"eval /nonexistent_run_dir", "not a run directory"},
      {"graph stats /nonexistent_run_dir", "not a run directory"},
      {"train --resume /nonexistent_run_dir", "not a run directory"},
      {"bench update --iters 0", "must be > 0"},
      {"bench blas --seconds 0", "--seconds must be > 0"},
      {"graph export " + dir + " --format svg --out /tmp/x.svg --max-edges -1",
       "--max-edges must be >= 0"},
      {"demo factorization --out " + dir + " --colors 9", "--colors"},
      {"demo factorization --out " + dir + " --group-dim 0", "--group-dim"},
  };
  for (const auto& [args, needle] : cases) {
    Result r = run(args);
    EXPECT_EQ(r.code, 2) << args << "\n" << r.out;
    EXPECT_NE(r.out.find(needle), std::string::npos) << args << "\n" << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << args << "\n" << r.out;
  }
  EXPECT_FALSE(fs::exists(dir + "/metrics.csv"));
}

TEST(Cli, DemoFactorizationWritesItsJsonFigureAndCurve) {
  std::string dir = (fs::temp_directory_path() / "dgrl_cli_demo").string();
  fs::remove_all(dir);
  Result r =
      run("demo factorization --out " + dir + " --steps 20 --eval-every 10 --colors 2 --codes 16");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("normalized mutual information"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(dgrl::read_file(dir + "/factorization.json"));
  EXPECT_EQ(j["settings"]["steps"], 20);
  EXPECT_EQ(j["curve"].size(), 2u);
  EXPECT_EQ(j["truth_read"], 1.0);
  const std::string csv = dgrl::read_file(dir + "/curve.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3) << csv;  // header + 2 points
  EXPECT_GT(fs::file_size(dir + "/factorization.png"), 100u);
}

TEST(Cli, FullDiskStopsTheRunCleanlyAndItResumes) {
  std::string dir = (fs::temp_directory_path() / "dgrl_cli_full").string();
  fs::remove_all(dir);
  // ulimit -f 200 (KiB): the first checkpoint (~140 KB) fits, the second (~230 KB) does not, and
  // its write fails with EFBIG just as it would with ENOSPC on a full disk.
  Result r = run_shell("bash -c 'ulimit -f 200; exec " + dgrl_exe() + " train " + config() + " " +
                       tiny_overrides() + " --out " + dir + "' 2>&1");
  EXPECT_EQ(r.code, 2) << r.out;
  std::string last = r.out.substr(r.out.rfind("error:"));
  EXPECT_NE(last.find("write failed: File too large"), std::string::npos) << r.out;
  EXPECT_EQ(std::count(last.begin(), last.end(), '\n'), 1) << r.out;
  // what was written before stays whole: the first checkpoint is the latest, nothing half-written
  EXPECT_EQ(dgrl::read_file(dir + "/checkpoints/latest"), "ckpt_000000000300.bin\n");
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_NE(e.path().extension(), ".tmp") << e.path();
  Result resumed = run("train --resume " + dir);
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_NE(resumed.out.find("resuming " + dir + " at step 300"), std::string::npos) << resumed.out;
  EXPECT_NE(resumed.out.find("steps 900"), std::string::npos) << resumed.out;
}

TEST(Cli, NonFiniteValueStopsWithExitCode3) {
  std::string dir = (fs::temp_directory_path() / "dgrl_cli_nan").string();
  fs::remove_all(dir);
  Result r =
      run("train " + config() + " " + tiny_overrides() + " train.fault_nan_step=450 --out " + dir);
  EXPECT_EQ(r.code, 3) << r.out;
  EXPECT_NE(r.out.find("step 450: non-finite observation[0] = nan"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir + "/checkpoints/ckpt_000000000300.bin"));
}

TEST(Cli, EnvsListsTasksWithProtocols) {
  Result r = run("envs --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_GE(j.size(), 2u);
  std::set<std::string> names;
  for (const auto& e : j) names.insert(e["name"].get<std::string>());
  for (const char* task : {"pointmaze-u", "pointmaze-large", "antmaze", "antmaze-sparse", "antpush",
                           "antfall", "ant-u", "ant-s", "ant-pi", "ant-omega", "antmaze-medium",
                           "antmaze-large", "antmaze-giant", "antmaze-complex", "antgather"})
    EXPECT_TRUE(names.count(task)) << task;
  Result x = run("envs show antpush --xml");
  ASSERT_EQ(x.code, 0) << x.out;
  EXPECT_EQ(x.out.rfind("<mujoco model=\"antpush\">", 0), 0u) << x.out.substr(0, 200);
  Result bad = run("envs show antmaze --protocol nope");
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("valid: hrac, dhrl"), std::string::npos) << bad.out;
  for (const auto& e : j) {
    EXPECT_GT(e["max_episode_steps"].get<int>(), 0);
    // AntGather has no goal to reach: its measure is the return, its threshold 0
    if (e["name"] != "antgather") {
      EXPECT_GT(e["success_threshold"].get<double>(), 0);
    }
    EXPECT_FALSE(e["protocol"].get<std::string>().empty());
  }
}

TEST(Cli, CompareTablesEveryHighLevelOfTheSameLowLevel) {
  std::string base =
      (fs::temp_directory_path() / ("dgrl_cli_compare_" + std::to_string(getpid()))).string();
  fs::remove_all(base);
  std::vector<std::string> dirs;
  for (int seed : {0, 1}) {
    std::string dir = base + "/graph_s" + std::to_string(seed);
    Result t = run("train " + config() + " " + tiny_overrides() + " seed=" + std::to_string(seed) +
                   " --out " + dir);
    ASSERT_EQ(t.code, 0) << t.out;
    Result e = run("eval " + dir + " --episodes 2 --high-level none");
    ASSERT_EQ(e.code, 0) << e.out;
    EXPECT_NE(e.out.find("path/geodesic"), std::string::npos) << e.out;
    EXPECT_TRUE(fs::exists(dir + "/eval_none.json"));
    // the same policy under other planner settings: its own file and row
    Result o = run("eval " + dir + " planner.horizon=3 planner.geometry=octomap --episodes 2");
    ASSERT_EQ(o.code, 0) << o.out;
    EXPECT_NE(o.out.find("geometry octomap"), std::string::npos) << o.out;
    EXPECT_TRUE(fs::exists(dir + "/eval_graph~horizon=3,geometry=octomap.json"));
    EXPECT_TRUE(fs::exists(dir + "/eval_graph~horizon=3,geometry=octomap_plans.jsonl"));
    EXPECT_EQ(o.out.find("changes nothing"), std::string::npos) << o.out;
    dirs.push_back(dir);
  }
  // pointmaze_u.yaml's own horizon: named in the file all the same, with a note that says so
  Result same =
      run("eval " + dirs[0] + " planner.horizon=10 planner.geometry=octomap --episodes 1");
  ASSERT_EQ(same.code, 0) << same.out;
  EXPECT_NE(same.out.find("note: planner.horizon=10 is this run's own setting and changes nothing, "
                          "though the file name (eval_graph~horizon=10,geometry=octomap.json) "
                          "lists it"),
            std::string::npos)
      << same.out;
  EXPECT_EQ(dgrl::count(same.out, "changes nothing"), 1) << same.out;
  fs::remove(dirs[0] + "/eval_graph~horizon=10,geometry=octomap.json");
  fs::remove(dirs[0] + "/eval_graph~horizon=10,geometry=octomap_plans.jsonl");
  Result bad_override = run("eval " + dirs[0] + " low.actor_critic.gamma=0.5 --episodes 1");
  EXPECT_EQ(bad_override.code, 2);
  EXPECT_NE(bad_override.out.find("only planner.KEY=VALUE"), std::string::npos) << bad_override.out;
  Result c = run("compare " + dirs[0] + " " + dirs[1] + " --json");
  ASSERT_EQ(c.code, 0) << c.out;
  auto j = nlohmann::json::parse(c.out);
  // graph (trained), none (dgrl eval) and graph under other planner settings, two seeds each
  ASSERT_EQ(j.size(), 3u);
  std::set<std::string> hls;
  for (const auto& row : j) {
    hls.insert(row["high_level"].get<std::string>());
    if (row["high_level"] == "graph~horizon=3,geometry=octomap") {
      EXPECT_EQ(row["geometry"], "octomap");
    }
    EXPECT_EQ(row["seeds"], 2);
    EXPECT_EQ(row["env"], "pointmaze-u");
    EXPECT_EQ(row["success_rate"].size(), 2u);
    EXPECT_TRUE(row.contains("steps_to_0.5") && row.contains("steps_to_0.8") &&
                row.contains("path_ratio") && row.contains("search_ms_per_decision") &&
                row.contains("replans_per_episode") && row.contains("success_ci95") &&
                row.contains("success_iqm_ci95") && row.contains("seeds_at_least_0.8"));
    // bootstrap intervals stay inside the success rate's range
    for (const auto& v : row["success_ci95"]) {
      if (!v.is_null()) {
        EXPECT_TRUE(v.get<double>() >= 0 && v.get<double>() <= 1) << row.dump();
      }
    }
    EXPECT_TRUE(row["flipped_rate"].is_null()) << "a point mass cannot flip";
  }
  EXPECT_EQ(hls, (std::set<std::string>{"graph", "none", "graph~horizon=3,geometry=octomap"}));
  Result table = run("compare " + dirs[0] + " " + dirs[1]);
  ASSERT_EQ(table.code, 0) << table.out;
  EXPECT_NE(table.out.find("success mean"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("IQM"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("percentile-bootstrap"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("flipped"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("DGRL+TD3 [trained: graph]"), std::string::npos) << table.out;
  // a low level trained on nearer HER goals is its own row, not a third seed
  const std::string near = base + "/near_s0";
  Result n = run("train " + config() + " " + tiny_overrides() +
                 " replay.her_future_steps=5 --out " + near);
  ASSERT_EQ(n.code, 0) << n.out;
  // ... and so is one that sees its goal relative to its own position (HRAC's controller input)
  const std::string rel = base + "/rel_s0";
  Result rl =
      run("train " + config() + " " + tiny_overrides() + " low.relative_goal=true --out " + rel);
  ASSERT_EQ(rl.code, 0) << rl.out;
  // ... and so is one with another number of code groups (the seed's ablation over G)
  const std::string g4 = base + "/g4_s0";
  Result rg = run("train " + config() + " " + tiny_overrides() + " low.vq.groups=4 --out " + g4);
  ASSERT_EQ(rg.code, 0) << rg.out;
  // ... and so is a graph planner trained with waypoints farther ahead
  const std::string h20 = base + "/h20_s0";
  Result rh =
      run("train " + config() + " " + tiny_overrides() + " planner.horizon=20 --out " + h20);
  ASSERT_EQ(rh.code, 0) << rh.out;
  Result both =
      run("compare " + dirs[0] + " " + near + " " + rel + " " + g4 + " " + h20 + " --json");
  ASSERT_EQ(both.code, 0) << both.out;
  std::set<std::string> agents;
  for (const auto& row : nlohmann::json::parse(both.out)) agents.insert(row["agent"]);
  EXPECT_TRUE(agents.count("DGRL+TD3 [trained: graph]")) << both.out;
  EXPECT_TRUE(agents.count("DGRL+TD3 (HER future <= 5) [trained: graph]")) << both.out;
  EXPECT_TRUE(agents.count("DGRL+TD3 (relative goal) [trained: graph]")) << both.out;
  EXPECT_TRUE(agents.count("DGRL+TD3 (G=4) [trained: graph]")) << both.out;
  EXPECT_TRUE(agents.count("DGRL+TD3 [trained: graph+horizon=20]")) << both.out;
  // a run trained for another number of steps is its own row, not a seed of the 900-step one
  const std::string longer = base + "/graph_1200_s0";
  Result lg =
      run("train " + config() + " " + tiny_overrides() + " total_steps=1200 --out " + longer);
  ASSERT_EQ(lg.code, 0) << lg.out;
  Result budgets = run("compare " + dirs[0] + " " + longer + " --json");
  ASSERT_EQ(budgets.code, 0) << budgets.out;
  std::set<long long> totals;
  for (const auto& row : nlohmann::json::parse(budgets.out)) {
    EXPECT_EQ(row["seeds"], 1) << budgets.out;
    totals.insert(row["total_steps"].get<long long>());
  }
  EXPECT_EQ(totals, (std::set<long long>{900, 1200})) << budgets.out;
  // a run named twice counts once; a copy of a run (the same seed) is pooled with a warning
  Result twice = run("compare " + dirs[0] + " " + dirs[0] + "/ --json");
  ASSERT_EQ(twice.code, 0) << twice.out;
  EXPECT_EQ(twice.out.find("warning"), std::string::npos) << twice.out;
  for (const auto& row : nlohmann::json::parse(twice.out)) EXPECT_EQ(row["seeds"], 1) << twice.out;
  const std::string copy = base + "/copy_of_graph_s0";
  fs::copy(dirs[0], copy, fs::copy_options::recursive);
  Result dup = run("compare " + dirs[0] + " " + copy);
  ASSERT_EQ(dup.code, 0) << dup.out;
  EXPECT_NE(dup.out.find("are both seed 0"), std::string::npos) << dup.out;
  Result bad = run("compare " + base + "/nothing");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 1) << bad.out;
  fs::remove_all(base);
}

TEST(Cli, BenchAgentsReportsTheCostSplitPerConfig) {
  Result r = run("bench agents " + config() + " --warmup 300 --steps 100 --json");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out.substr(r.out.find('[')));
  ASSERT_EQ(j.size(), 1u);
  const auto& row = j[0];
  EXPECT_EQ(row["learning_steps"], 100);
  EXPECT_GT(row["update_s"].get<double>(), 0);
  EXPECT_GT(row["env_s"].get<double>(), 0);
  EXPECT_LE(
      row["env_s"].get<double>() + row["update_s"].get<double>() + row["plan_s"].get<double>(),
      row["seconds"].get<double>() * 1.001);
  EXPECT_GT(row["hours_per_1M_steps"].get<double>(), 0);
}

}  // namespace

namespace {

// dgrl bench blas times each OpenBLAS kernel set in a process of its own: every set it reports
// ran the kernels it was asked for, with sums that agree with double precision, and the fastest
// it names is one of them (which one depends on the CPU: SandyBridge on one AMD VM, SkylakeX on an
// AVX-512 one).
TEST(Cli, BenchBlasTimesEachKernelSetThisCpuRuns) {
  Result r = run("bench blas --json --seconds 0.01 --update-iters 2 --rounds 1");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  std::set<std::string> ran;
  int in_use = 0;
  for (const auto& set : j["sets"]) {
    in_use += set["in_use"].get<bool>();
    if (set.contains("error")) continue;
    ran.insert(set["core"].get<std::string>());
    for (const char* p : {"fwd_128", "fwd_1024", "bwd_input", "bwd_weight"})
      EXPECT_GT(set["gflops"][p].get<double>(), 0) << set.dump();
    EXPECT_LT(set["max_rel_error"].get<double>(), 1e-4) << set.dump();
    EXPECT_GT(set["td3_updates_per_s"].get<double>(), 0) << set.dump();
  }
  EXPECT_EQ(in_use, 1) << r.out;
  EXPECT_TRUE(ran.count("Prescott")) << r.out;  // SSE3: every x86-64 CPU dgrl runs on
  EXPECT_TRUE(ran.count(j["best"].get<std::string>())) << r.out;
  Result best =
      run_shell(dgrl_exe() + " bench blas --best --seconds 0.01 --update-iters 2 --rounds 1");
  ASSERT_EQ(best.code, 0) << best.out;
  ASSERT_FALSE(best.out.empty());
  EXPECT_TRUE(ran.count(best.out.substr(0, best.out.size() - 1))) << best.out;  // one line
}

// --version names the build: the project version and the commit (core/build_info.h).
TEST(Cli, VersionNamesTheCommit) {
  Result r = run_shell(dgrl_exe() + " --version 2>&1");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(r.out.rfind(std::string(dgrl::build_version_number()) + "+" + dgrl::build_commit(), 0),
            0u)
      << r.out;
}

// Started without OPENBLAS_CORETYPE, dgrl runs OpenBLAS kernels that suit the CPU (on CPUs that
// Debian's OpenBLAS misreads it sets the variable and execs itself again) and says which.
TEST(Cli, BenchUpdateReportsBlasKernelsForThisCpu) {
  Result r = run_shell("env -u OPENBLAS_CORETYPE -u DGRL_BLAS_DETECTED " + dgrl_exe() +
                       " bench update --hidden 16,16 --batch 8 --iters 3 --json 2>&1");
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = nlohmann::json::parse(r.out.substr(r.out.find('{')));
  const std::string blas = j["blas"];
  EXPECT_EQ(blas.rfind("BLAS: OpenBLAS ", 0), 0u) << blas;
  EXPECT_EQ(blas.find("fallback"), std::string::npos) << blas;
}

}  // namespace
