// Trainer: a tiny real run (MuJoCo point maze, libtorch TD3, goal graph) end to end, resume after
// an interruption reproducing an uninterrupted run exactly, and run-directory misuse.
#include "agent/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/build_info.h"
#include "core/error.h"
#include "core/fs.h"
#include "core/machine.h"
#include "learning/threads.h"
#include "test_util.h"
#include "viz/tensorboard.h"

namespace dgrl {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("dgrl_test_" + name)).string();
  fs::remove_all(d);
  return d;
}

RunConfig tiny_config() {
  RunConfig c;
  c.env = "pointmaze-u";
  c.seed = 7;
  c.high_level = "graph";
  c.train.total_steps = 1200;
  c.train.warmup_steps = 300;
  c.train.eval_interval = 400;
  c.train.eval_episodes = 2;
  c.train.final_eval_episodes = 3;
  c.train.checkpoint_interval = 400;
  c.train.graph_interval = 300;
  c.low.td3.hidden = {32, 32};
  c.low.td3.batch_size = 32;
  c.low.vq.hidden = {16};
  c.low.vq.codes = 8;
  c.planner.min_nodes = 2;
  c.replay.capacity = 20000;
  return c;
}

// metrics.csv without the wall-clock columns
std::vector<std::string> learning_rows(const std::string& dir) {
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
std::vector<std::string> tensorboard_rows(const std::string& dir) {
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

TEST(Trainer, TinyRunWritesACompleteRunDirectory) {
  pin_compute_threads();
  std::string dir = fresh_dir("tiny");
  RunSummary s;
  {
    Trainer t(tiny_config(), dir);
    s = t.run();
    EXPECT_EQ(s.steps, 1200);
    EXPECT_GT(t.graph().num_nodes(), 1);
    EXPECT_GT(t.graph().num_edges(), 0);
  }
  for (const char* f :
       {"config.yaml", "metrics.csv", "graph.json", "final_eval.json", "checkpoints/latest"})
    EXPECT_TRUE(file_exists(dir + "/" + f)) << f;
  EXPECT_EQ(learning_rows(dir).size(), 1u + 3u);  // header + evals at 400, 800, 1200
  auto j = nlohmann::json::parse(read_file(dir + "/final_eval.json"));
  EXPECT_EQ(j["episodes"], 3);
  EXPECT_GE(j["success_rate"].get<double>(), 0.0);
  EXPECT_LE(j["success_rate"].get<double>(), 1.0);
  // checkpoints rotate down to keep_checkpoints
  int ckpts = 0;
  for (const auto& e : fs::directory_iterator(dir + "/checkpoints"))
    ckpts += e.path().extension() == ".bin";
  EXPECT_EQ(ckpts, 2);

  // open() restores the trained state: evaluation under both high levels works
  auto t = Trainer::open(dir);
  EXPECT_EQ(t->steps(), 1200);
  EvalResult g = t->evaluate("graph", 2), n = t->evaluate("none", 2);
  EXPECT_EQ(g.episodes, 2);
  EXPECT_EQ(n.high_level, "none");
  // evaluation is deterministic
  EXPECT_EQ(t->evaluate("graph", 2).mean_steps, g.mean_steps);
  EXPECT_THROW(Trainer(tiny_config(), dir), Error);  // a run is never overwritten
}

TEST(Trainer, ResumeAfterInterruptionMatchesAnUninterruptedRun) {
  pin_compute_threads();
  std::string a = fresh_dir("straight"), b = fresh_dir("interrupted");
  RunSummary sa, sb;
  { sa = Trainer(tiny_config(), a).run(); }
  {
    Trainer t(tiny_config(), b);
    RunSummary partial = t.run(/*stop_after_steps=*/500);
    EXPECT_LT(partial.steps, 1200);
  }
  { sb = Trainer::resume(b)->run(); }
  EXPECT_EQ(learning_rows(a), learning_rows(b));
  // the TensorBoard file holds the same rows, each step once, after the resume too
  EXPECT_EQ(tensorboard_rows(a), tensorboard_rows(b));
  EXPECT_EQ(tensorboard_rows(a).size(), learning_rows(a).size() - 1);
  EXPECT_EQ(sa.final_eval.success_rate, sb.final_eval.success_rate);
  EXPECT_EQ(sa.final_eval.mean_steps, sb.final_eval.mean_steps);
  // the learners behave bit-identically (the archives themselves may number tensors differently)
  auto ta = Trainer::open(a), tb = Trainer::open(b);
  Rng r(9);
  for (int i = 0; i < 20; ++i) {
    double obs[4] = {r.uniform(-2, 10), r.uniform(-2, 10), r.uniform(-3, 3), r.uniform(-3, 3)};
    Subgoal sg;
    sg.goal = {r.uniform(-2, 10), r.uniform(-2, 10)};
    double x[2], y[2];
    ta->agent().act(obs, sg, x);
    tb->agent().act(obs, sg, y);
    EXPECT_EQ(x[0], y[0]);
    EXPECT_EQ(x[1], y[1]);
    EXPECT_EQ(ta->agent().encode(sg.goal.data()), tb->agent().encode(sg.goal.data()));
  }
  EXPECT_EQ(ta->graph().to_json(), tb->graph().to_json());

  // history.json names the build of each stretch: one start for the straight run, a start and a
  // resume (where the first part stopped) for the interrupted one
  auto ha = nlohmann::json::parse(read_file(a + "/history.json"));
  auto hb = nlohmann::json::parse(read_file(b + "/history.json"));
  ASSERT_EQ(ha.size(), 1u);
  ASSERT_EQ(hb.size(), 2u);
  EXPECT_EQ(hb[0]["event"], "start");
  EXPECT_EQ(hb[0]["step"], 0);
  EXPECT_EQ(hb[1]["event"], "resume");
  EXPECT_GT(hb[1]["step"].get<long long>(), 0);
  EXPECT_LT(hb[1]["step"].get<long long>(), 1200);  // where the interrupted part stopped
  EXPECT_EQ(hb[1]["commit"], build_commit());
  EXPECT_EQ(hb[1]["dgrl"], build_version());
  EXPECT_EQ(hb[1]["cpu"], cpu_description());  // and the machine that trained the stretch
  // a finished run that is asked to go on trains nothing and records nothing
  Trainer::resume(a)->run();
  EXPECT_EQ(nlohmann::json::parse(read_file(a + "/history.json")).size(), 1u);
  // and the evaluation says which build made it
  EXPECT_EQ(nlohmann::json::parse(read_file(a + "/final_eval.json"))["dgrl"], build_version());
  EXPECT_EQ(nlohmann::json::parse(read_file(a + "/final_eval.json"))["cpu"], cpu_description());
}

// history.json is informational: a damaged one is set aside and training goes on.
TEST(Trainer, ADamagedHistoryIsKeptAsideAndTrainingGoesOn) {
  pin_compute_threads();
  std::string d = fresh_dir("history");
  { Trainer(tiny_config(), d).run(/*stop_after_steps=*/450); }
  write_file_atomic(d + "/history.json", "{\"cut short");
  Trainer::resume(d)->run(/*stop_after_steps=*/10);
  EXPECT_EQ(read_file(d + "/history.json.damaged"), "{\"cut short");
  auto h = nlohmann::json::parse(read_file(d + "/history.json"));
  ASSERT_EQ(h.size(), 1u);
  EXPECT_EQ(h[0]["event"], "resume");
}

// The share of random steps column of a run's metrics.csv (planner.explore_random_steps).
std::vector<double> random_shares(const std::string& dir) {
  std::istringstream in(read_file(dir + "/metrics.csv"));
  std::string line, cell;
  std::getline(in, line);
  std::istringstream head(line);
  int col = -1;
  for (int i = 0; std::getline(head, cell, ','); ++i)
    if (cell == "train/random_share") col = i;
  std::vector<double> out;
  if (col < 0) return out;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    for (int i = 0; std::getline(cells, cell, ','); ++i)
      if (i == col) out.push_back(std::atof(cell.c_str()));
  }
  return out;
}

TEST(Trainer, RandomStepsAtTheEdgeOfTheGraphAreLoggedAndResumeExactly) {
  pin_compute_threads();
  RunConfig c = tiny_config();
  c.planner.explore_frontier = 1;
  c.planner.explore_random_steps = 40;
  c.planner.frontier_radius = 4;  // an untrained policy has to arrive near its edge node
  c.train.total_steps = 3000;     // 9 episodes after the warm-up, for an untrained policy to arrive
  c.train.eval_interval = 1000;
  c.train.checkpoint_interval = 1000;
  std::string a = fresh_dir("random_straight"), b = fresh_dir("random_interrupted");
  { Trainer(c, a).run(); }
  const std::vector<double> shares = random_shares(a);
  ASSERT_EQ(shares.size(), 3u);
  EXPECT_GT(*std::max_element(shares.begin(), shares.end()), 0);
  for (double x : shares) EXPECT_LE(x, 1);
  {
    Trainer t(c, b);
    t.run(/*stop_after_steps=*/1500);
  }
  { Trainer::resume(b)->run(); }
  EXPECT_EQ(learning_rows(a), learning_rows(b));
  // without the option the column is absent
  std::string d = fresh_dir("random_off");
  { Trainer t(tiny_config(), d); }
  EXPECT_EQ(read_file(d + "/metrics.csv").find("random_share"), std::string::npos);
}

// Number of metrics rows (without the header) and whether their steps strictly increase.
std::pair<int, bool> metric_steps(const std::string& dir) {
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

TEST(Trainer, NonFiniteObservationStopsTheRunAndKeepsItsCheckpoint) {
  pin_compute_threads();
  std::string dir = fresh_dir("nan_stop");
  RunConfig c = tiny_config();
  c.train.fault_nan_step = 650;  // after the checkpoint at step ~400
  {
    Trainer t(c, dir);
    try {
      t.run();
      FAIL() << "no RunStopped";
    } catch (const RunStopped& e) {
      std::string m = e.what();
      EXPECT_NE(m.find("step 650: non-finite observation[0] = nan"), std::string::npos) << m;
      EXPECT_NE(m.find("train.on_nonfinite"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos);
    }
  }
  EXPECT_NE(read_file(dir + "/guard.log").find("step 650"), std::string::npos);
  // the run stays resumable from its last checkpoint (the fault fires once per process, so a
  // resumed run without the testing aid would finish; here it fires again, as configured)
  auto t = Trainer::open(dir);
  EXPECT_GE(t->steps(), 400);
  EXPECT_LT(t->steps(), 650);
}

TEST(Trainer, NonFiniteValueRollsBackToTheLastCheckpointAndFinishes) {
  pin_compute_threads();
  std::string dir = fresh_dir("nan_rollback");
  RunConfig c = tiny_config();
  c.train.fault_nan_step = 650;
  c.train.on_nonfinite = "rollback";
  RunSummary s = Trainer(c, dir).run();
  EXPECT_EQ(s.steps, 1200);
  std::string log = read_file(dir + "/guard.log");
  EXPECT_NE(log.find("rolled back to the checkpoint at step"), std::string::npos) << log;
  EXPECT_NE(log.find("rollback 1 of 3"), std::string::npos) << log;
  auto [rows, increasing] = metric_steps(dir);
  EXPECT_EQ(rows, 3);  // evals at 400, 800, 1200: the rolled-back stretch is logged once
  EXPECT_TRUE(increasing);
}

TEST(Trainer, RollbackWithoutACheckpointStops) {
  pin_compute_threads();
  std::string dir = fresh_dir("nan_early");
  RunConfig c = tiny_config();
  c.train.fault_nan_step = 100;  // before the first checkpoint
  c.train.on_nonfinite = "rollback";
  try {
    Trainer(c, dir).run();
    FAIL() << "no RunStopped";
  } catch (const RunStopped& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint to roll back to"), std::string::npos)
        << e.what();
  }
}

TEST(Trainer, CorruptNewestCheckpointFallsBackToTheOlderOne) {
  pin_compute_threads();
  std::string dir = fresh_dir("fallback");
  { Trainer(tiny_config(), dir).run(); }
  std::string newest = read_file(dir + "/checkpoints/latest");
  newest.pop_back();
  std::string path = dir + "/checkpoints/" + newest;
  std::string bytes = read_file(path);
  write_file_atomic(path, bytes.substr(0, bytes.size() / 2));
  auto t = Trainer::open(dir);
  EXPECT_GE(t->steps(), 800);  // the kept older checkpoint (the first after step 800)
  EXPECT_LT(t->steps(), 1200);
  EXPECT_EQ(read_file(path).size(), bytes.size() / 2);  // the damaged file is left as it was
  // with no readable checkpoint at all, the error names the damaged newest one
  for (const auto& e : fs::directory_iterator(dir + "/checkpoints"))
    if (e.path().extension() == ".bin") write_file_atomic(e.path().string(), "garbage");
  std::string err = error_of([&] { Trainer::open(dir); });
  EXPECT_NE(err.find(newest), std::string::npos) << err;
  EXPECT_NE(err.find("no older checkpoint"), std::string::npos) << err;  // and says what to do
}

TEST(Trainer, GeometryCheckedPlannerTrainsAndEvaluates) {
  pin_compute_threads();
  for (const char* geometry : {"map", "octomap"}) {
    std::string dir = fresh_dir(std::string("geometry_") + geometry);
    RunConfig c = tiny_config();
    c.planner.geometry = geometry;
    Trainer t(c, dir);
    RunSummary s = t.run();
    EXPECT_EQ(s.steps, 1200);
    ASSERT_NE(t.geometry(), nullptr) << geometry;
    EXPECT_EQ(t.geometry()->name(), geometry);
    // the eval start is free in the walls map; the learned map knows it once visited
    if (std::string(geometry) == "map") {
      EXPECT_TRUE(t.geometry()->free(0, 0));
    }
    EXPECT_FALSE(t.geometry()->free(0, 4)) << geometry;  // inside the wall in both
    EvalResult r = t.evaluate("graph", 2);
    EXPECT_EQ(r.episodes, 2);
    // an opened run checks with the same map it trained with
    auto opened = Trainer::open(dir);
    ASSERT_NE(opened->geometry(), nullptr) << geometry;
    for (double x = -2; x <= 10; x += 0.9)
      for (double y = -2; y <= 10; y += 0.9)
        EXPECT_EQ(opened->geometry()->motion_free(0, 0, x, y),
                  t.geometry()->motion_free(0, 0, x, y))
            << geometry << " " << x << "," << y;
  }
  // the learned map is checkpointed as it was at the last graph rebuild, so an interrupted
  // run resumes exactly (the replay has moved on since that rebuild)
  RunConfig c = tiny_config();
  c.planner.geometry = "octomap";
  std::string a = fresh_dir("octomap_straight"), b = fresh_dir("octomap_interrupted");
  { Trainer(c, a).run(); }
  { Trainer(c, b).run(/*stop_after_steps=*/700); }
  { Trainer::resume(b)->run(); }
  EXPECT_EQ(learning_rows(a), learning_rows(b));
}

TEST(Trainer, EvaluationMayChangeOnlyThePlannerSettings) {
  pin_compute_threads();
  std::string dir = fresh_dir("planner_overrides");
  RunConfig c = tiny_config();  // trained without a geometry
  { Trainer(c, dir).run(); }
  auto t = Trainer::open(dir);
  ASSERT_EQ(t->geometry(), nullptr);
  t->override_planner({"planner.horizon=3", "planner.geometry=octomap"});
  EXPECT_EQ(t->config().planner.horizon, 3);
  // the occupancy map is learned from the checkpoint's replay
  ASSERT_NE(t->geometry(), nullptr);
  EXPECT_EQ(t->geometry()->name(), "octomap");
  EXPECT_FALSE(t->geometry()->free(0, 4));
  EXPECT_EQ(t->evaluate("graph", 2).geometry, "octomap");
  t->override_planner({"planner.geometry=none"});
  EXPECT_EQ(t->geometry(), nullptr);
  // searches cut short by their budget are counted, so `dgrl eval` can say so
  EvalResult full = t->evaluate("graph", 2);
  EXPECT_GT(full.searches, 0);
  EXPECT_EQ(full.searches_limited, 0);
  t->override_planner({"planner.max_expansions=1"});
  EvalResult cut = t->evaluate("graph", 2);
  EXPECT_GT(cut.searches_limited, 0);
  EXPECT_LE(cut.searches_limited, cut.searches);
  t->override_planner({"planner.max_expansions=0"});
  for (const std::string bad : {"low.td3.gamma=0.5", "seed=3", "planner.horizon=ten",
                                "planner.no_such_key=1", "planner.horizon"}) {
    try {
      t->override_planner({bad});
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("planner"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(t->config().planner.horizon, 3);  // a refused change leaves the settings as they were
}

RunConfig tiny_learned_config() {
  RunConfig c = tiny_config();
  c.high_level = "learned";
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
  c.replay.goal_source = "subgoal";
  c.replay.her_strategy = "none";
  return c;
}

// The last metrics.csv row by column name.
std::map<std::string, double> last_metrics(const std::string& dir) {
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

TEST(Trainer, LearnedHighLevelResumesExactlyAndEvaluatesUnderEveryHighLevel) {
  pin_compute_threads();
  std::string a = fresh_dir("learned_straight"), b = fresh_dir("learned_interrupted");
  RunSummary sa, sb;
  { sa = Trainer(tiny_learned_config(), a).run(); }
  {
    Trainer t(tiny_learned_config(), b);
    t.run(/*stop_after_steps=*/500);
  }
  { sb = Trainer::resume(b)->run(); }
  EXPECT_EQ(learning_rows(a), learning_rows(b));
  // the manager's statistics are logged in the hl/ columns
  auto last = last_metrics(a);
  ASSERT_TRUE(last.count("hl/critic_loss")) << read_file(a + "/metrics.csv");
  EXPECT_GT(last["hl/critic_loss"], 0);
  EXPECT_GT(last["hl/adjacency_loss"], 0);
  EXPECT_GE(last["hl/correction_kept"], 0);
  EXPECT_LE(last["hl/correction_kept"], 1);
  EXPECT_EQ(sa.final_eval.high_level, "learned");
  EXPECT_EQ(sa.final_eval.mean_steps, sb.final_eval.mean_steps);
  EXPECT_EQ(sa.final_eval.mean_final_distance, sb.final_eval.mean_final_distance);
  auto ta = Trainer::open(a), tb = Trainer::open(b);
  ASSERT_NE(ta->manager(), nullptr);
  EXPECT_GT(ta->manager()->transitions(), 1200 / 5 - 10);  // one per k steps (partials included)
  EXPECT_TRUE(ta->manager()->adjacency_trained());         // 1200 states > adj_interval
  EXPECT_GT(ta->manager()->updates(), 0);
  double obs[4] = {1, 2, 0, 0}, goal[2] = {0, 8};
  EXPECT_EQ(ta->manager()->propose(obs, goal, nullptr), tb->manager()->propose(obs, goal, nullptr));
  // the same low level under each high level
  for (const char* hl : {"learned", "graph", "none"}) {
    EvalResult r = ta->evaluate(hl, 2);
    EXPECT_EQ(r.high_level, hl);
    EXPECT_EQ(r.episodes, 2);
  }
  // a run trained with the graph planner has no learned high level to evaluate
  std::string g = fresh_dir("graph_only");
  { Trainer(tiny_config(), g).run(); }
  EXPECT_THROW(Trainer::open(g)->evaluate("learned", 1), Error);
}

// A run started before the hl/ columns existed keeps the columns its metrics.csv began with; a
// header with a column dgrl does not know is a one-line error.
TEST(Trainer, ResumedRunKeepsTheColumnsItsMetricsFileBeganWith) {
  pin_compute_threads();
  RunConfig c = tiny_learned_config();
  c.train.total_steps = 800;
  std::string d = fresh_dir("old_columns");
  { Trainer(c, d).run(/*stop_after_steps=*/400); }
  // rewrite the file as an older dgrl wrote it: the base columns only
  std::string old_header;
  for (size_t i = 0; i < kMetricColumns.size(); ++i)
    old_header += (i ? "," : "") + kMetricColumns[i];
  write_file_atomic(d + "/metrics.csv", old_header + "\n");
  { Trainer::resume(d)->run(); }
  std::istringstream in(read_file(d + "/metrics.csv"));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, old_header);
  int rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    EXPECT_EQ(std::count(line.begin(), line.end(), ','),
              std::count(old_header.begin(), old_header.end(), ','));
  }
  EXPECT_GT(rows, 0);

  write_file_atomic(d + "/metrics.csv", old_header + ",bogus/column\n");
  try {
    Trainer::resume(d);
    ADD_FAILURE() << "an unknown column was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown column 'bogus/column'"), std::string::npos)
        << e.what();
  }
}

TEST(Trainer, SacAndRisLearnersTrainResumeAndEvaluate) {
  pin_compute_threads();
  for (const char* algo : {"sac", "ris"}) {
    RunConfig c = tiny_config();
    c.high_level = "none";
    c.low.algo = algo;
    c.train.total_steps = 800;
    std::string a = fresh_dir(std::string("algo_") + algo),
                b = fresh_dir(std::string("algo_") + algo + "_resumed");
    RunSummary sa = Trainer(c, a).run();
    {
      Trainer t(c, b);
      t.run(/*stop_after_steps=*/400);
    }
    RunSummary sb = Trainer::resume(b)->run();
    EXPECT_EQ(learning_rows(a), learning_rows(b)) << algo;
    EXPECT_EQ(sa.final_eval.mean_final_distance, sb.final_eval.mean_final_distance) << algo;
    EXPECT_EQ(Trainer::open(a)->agent().settings().algo, algo);
  }
}

TEST(Trainer, CriticEdgeCostsReplaceTheObservedSteps) {
  pin_compute_threads();
  std::string dir = fresh_dir("critic_costs");
  RunConfig c = tiny_config();
  c.graph.edge_cost = "critic";
  c.planner.prune_after = 1;
  Trainer t(c, dir);
  t.run();
  const GoalGraph& g = t.graph();
  ASSERT_GT(g.num_edges(), 0);
  int overridden = 0;
  for (const GraphEdge& e : g.edges()) {
    overridden += e.cost_overridden;
    EXPECT_TRUE(std::isfinite(e.cost));
    EXPECT_GT(e.cost, 0);
  }
  EXPECT_EQ(overridden, g.num_edges());
  EXPECT_EQ(t.evaluate("graph", 2).episodes, 2);
  // the final evaluation's episodes, one line each (this tiny graph finds no path yet)
  std::istringstream plans(read_file(dir + "/plans.jsonl"));
  std::string line;
  int lines = 0;
  while (std::getline(plans, line)) {
    auto ep = nlohmann::json::parse(line);
    EXPECT_EQ(ep["episode"], lines++);
    // the whole observation where it ended (the point maze's: x, y and their velocities)
    EXPECT_EQ(ep["end_observation"].size(), 4u);
  }
  EXPECT_EQ(lines, c.train.final_eval_episodes);
  // a plan is written as code tuples with their goal-space prototypes
  ASSERT_GE(g.num_nodes(), 2);
  std::vector<EpisodeTrace> traces(1);
  traces[0].plans = {{0, 1}};
  traces[0].start = {0, 0};
  traces[0].goal = {3, 4};
  traces[0].achieved = {{1, 0}, {3, 1}, {2, 2}};
  traces[0].end_observation = {2, 2, 0.5, -0.5};
  auto j = nlohmann::json::parse(t.plans_jsonl(traces));
  EXPECT_EQ(j["end_observation"].get<std::vector<double>>(), traces[0].end_observation);
  // where it ended and how close it came (sqrt 5 from the goal at the end, (2, 2))
  EXPECT_EQ(j["end"].get<std::vector<double>>(), (std::vector<double>{2, 2}));
  EXPECT_DOUBLE_EQ(j["closest_distance"].get<double>(), std::sqrt(5.0));
  EXPECT_EQ(j["steps"], 3);
  ASSERT_EQ(j["plans"].size(), 1u);
  for (int n : {0, 1}) {
    EXPECT_EQ(j["plans"][0][n]["node"], n);
    EXPECT_EQ(j["plans"][0][n]["code"].get<CodeTuple>(), g.node(n).code);
    EXPECT_EQ(j["plans"][0][n]["goal"].get<std::vector<double>>(), g.node(n).mean_goal);
  }
}

TEST(Trainer, EvaluatesUnderAnotherNamedProtocolOfTheTask) {
  pin_compute_threads();
  std::string dir = fresh_dir("ant_protocols");
  RunConfig c = tiny_config();
  c.env = "antmaze";
  c.env_protocol = "hrac";
  c.train.total_steps = 400;
  c.train.warmup_steps = 200;
  c.train.eval_interval = 400;
  c.train.eval_episodes = 1;
  c.train.final_eval_episodes = 1;
  c.train.checkpoint_interval = 400;
  c.train.graph_interval = 200;
  Trainer t(c, dir);
  t.run();
  EvalResult loose = t.evaluate("none", 1);
  EvalResult strict = t.evaluate("none", 1, nullptr, {}, EvalOptions{"dhrl"});
  EXPECT_EQ(loose.protocol_name, "hrac");
  EXPECT_EQ(strict.protocol_name, "dhrl");
  EXPECT_NE(strict.protocol.find("<= 0.5"), std::string::npos) << strict.protocol;
  EXPECT_NE(loose.protocol.find("<= 5"), std::string::npos) << loose.protocol;
  EXPECT_GT(loose.geodesic, 16.0);  // around the U's inner wall, not through it
  EXPECT_THROW(t.evaluate("none", 1, nullptr, {}, EvalOptions{"nope"}), Error);
  // an ant can flip: the evaluation counts the episodes that ended on its back, as their end
  // observations (qpos[3:7], the torso quaternion) tell, and the metrics log both shares
  std::vector<EpisodeTrace> traces;
  EvalResult e = t.evaluate("none", 2, &traces);
  ASSERT_EQ(traces.size(), 2u);
  int on_back = 0;
  for (const EpisodeTrace& tr : traces) {
    const Vec& o = tr.end_observation;
    on_back += o[3] * o[3] + o[6] * o[6] < o[4] * o[4] + o[5] * o[5];
  }
  EXPECT_TRUE(e.can_flip);
  EXPECT_DOUBLE_EQ(e.flipped_rate, on_back / 2.0);
  // with no high level the subgoal is the goal: its distance is the one to the goal before each
  // step, averaged over every step of both episodes
  double to_goal = 0;
  size_t steps = 0;
  for (const EpisodeTrace& tr : traces) {
    for (size_t i = 0; i < tr.achieved.size(); ++i) {
      const Vec& a = i == 0 ? tr.start : tr.achieved[i - 1];
      to_goal += std::hypot(a[0] - tr.goal[0], a[1] - tr.goal[1]);
    }
    steps += tr.achieved.size();
  }
  EXPECT_NEAR(e.subgoal_distance, to_goal / steps, 1e-9);
  EXPECT_EQ(nlohmann::json::parse(e.to_json())["flipped_rate"].get<double>(), e.flipped_rate);
  const std::string header = read_file(dir + "/metrics.csv").substr(0, 4096);
  EXPECT_NE(header.find("rollout/flipped_rate,eval/flipped_rate"), std::string::npos);
  // a point mass cannot: neither its evaluation file nor its metrics mention flips
  const std::string pdir = fresh_dir("point_no_flips");
  RunConfig pc = tiny_config();
  pc.train.total_steps = 400;
  Trainer p(pc, pdir);
  p.run();
  EXPECT_FALSE(nlohmann::json::parse(p.evaluate("none", 1).to_json()).contains("flipped_rate"));
  EXPECT_EQ(read_file(pdir + "/metrics.csv").find("flipped"), std::string::npos);
}

// The total size of a directory's checkpoint files.
uintmax_t checkpoint_bytes(const std::string& dir) {
  uintmax_t n = 0;
  for (const auto& e : fs::directory_iterator(dir + "/checkpoints"))
    if (e.path().extension() == ".bin") n += fs::file_size(e.path());
  return n;
}

// dgrl export: the model alone evaluates exactly as its run, under each high level, and is
// never trained on.
TEST(Trainer, AnExportedModelEvaluatesAsItsRunAndCannotBeResumed) {
  pin_compute_threads();
  const std::string run = fresh_dir("export_run"), model = fresh_dir("export_model");
  RunConfig c = tiny_learned_config();
  c.train.keep_checkpoints = 1;
  { Trainer(c, run).run(); }
  auto t = Trainer::open(run);
  t->export_model(model);
  EXPECT_FALSE(fs::exists(model + ".tmp-export"));
  for (const char* f :
       {"config.yaml", "model.json", "final_eval.json", "metrics.csv", "checkpoints/latest"})
    EXPECT_TRUE(fs::exists(model + "/" + f)) << f;
  EXPECT_LT(checkpoint_bytes(model), checkpoint_bytes(run) / 2);
  auto meta = nlohmann::json::parse(read_file(model + "/model.json"));
  EXPECT_EQ(meta["source"], run);
  EXPECT_EQ(meta["step"], 1200);
  auto m = Trainer::open(model);
  EXPECT_TRUE(m->exported());
  EXPECT_FALSE(t->exported());
  EXPECT_EQ(m->steps(), t->steps());
  EXPECT_EQ(m->graph().num_nodes(), t->graph().num_nodes());
  EXPECT_EQ(m->graph().num_edges(), t->graph().num_edges());
  for (const char* hl : {"learned", "graph", "none"}) {
    SCOPED_TRACE(hl);
    std::vector<EpisodeTrace> ta, tm;
    EvalResult a = t->evaluate(hl, 3, &ta), b = m->evaluate(hl, 3, &tm);
    EXPECT_EQ(a.success_rate, b.success_rate);
    EXPECT_EQ(a.mean_steps, b.mean_steps);
    EXPECT_EQ(a.mean_final_distance, b.mean_final_distance);
    EXPECT_EQ(t->plans_jsonl(ta), m->plans_jsonl(tm));
  }
  EXPECT_THROW(Trainer::resume(model), Error);
  EXPECT_THROW(m->override_planner({"planner.geometry=octomap"}), Error);
  EXPECT_THROW(t->export_model(model), Error);  // never over an existing directory
  // a model exported from a model is the same model
  const std::string again = fresh_dir("export_again");
  m->export_model(again);
  EXPECT_EQ(Trainer::open(again)->evaluate("learned", 2).mean_final_distance,
            t->evaluate("learned", 2).mean_final_distance);
}

TEST(Trainer, AnExportedRisModelActsAsItsRun) {
  pin_compute_threads();
  RunConfig c = tiny_config();
  c.high_level = "none";
  c.low.algo = "ris";
  c.train.total_steps = 800;
  const std::string run = fresh_dir("export_ris"), model = fresh_dir("export_ris_model");
  { Trainer(c, run).run(); }
  auto t = Trainer::open(run);
  t->export_model(model);
  EvalResult a = t->evaluate("none", 2), b = Trainer::open(model)->evaluate("none", 2);
  EXPECT_EQ(a.mean_final_distance, b.mean_final_distance);
  EXPECT_EQ(a.mean_steps, b.mean_steps);
}

TEST(Trainer, OpenRejectsWhatIsNotARun) {
  std::string dir = fresh_dir("notarun");
  fs::create_directories(dir);
  EXPECT_THROW(Trainer::open(dir), Error);
}

}  // namespace
}  // namespace dgrl
