// RunStore and RunLock: the run directory alone (checkpoint rotation, the damaged-newest
// fallback, one writer at a time), and through the Trainer: history.json, export, resume of a
// run killed before its first checkpoint.
#include "agent/run_store.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/error.h"
#include "core/fs.h"
#include "fixtures.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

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
  c.high_level = HighLevelKind::kNone;
  c.low.algo = LowLevelAlgo::kRIS;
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

// A retired key (ConfigSchema::retire) still counts in the hash at its kept value, as it did
// when a run whose config.yaml lists it wrote its checkpoints: the shipped model, written before
// the planner's exploration options were removed, opens.
TEST(RunStore, RetiredKeysHashAsTheyDidWhenTheyWereKeys) {
  RunConfig cfg;
  EXPECT_EQ(config_hash(cfg, {"seed", "planner.recover_steps", "total_steps"}),
            "v2:" + std::to_string(fnv1a64("planner.recover_steps=0\nseed=0\n")));
  RunStore model(std::string(DGRL_SOURCE_DIR) + "/experiments/runs/antmaze/graph_s0/model");
  std::vector<std::string> keys;
  cfg = model.read_config(&keys);
  EXPECT_NE(std::find(keys.begin(), keys.end(), "planner.explore_frontier"), keys.end());
  std::string path;
  EXPECT_EQ(model.read_checkpoint("", &path).config_hash, config_hash(cfg, keys)) << path;
  auto t = Trainer::open(model.dir());
  EXPECT_EQ(t->config().planner.horizon, 20);
}

Checkpoint tiny_checkpoint(long long step) {
  Checkpoint ck;
  ck.step = step;
  ck.config_hash = "h";
  ck.sections["graph"] = "{\"step\": " + std::to_string(step) + "}";
  return ck;
}

TEST(RunStore, CheckpointsRotateAndADamagedNewestFallsBackToAnOlderOne) {
  const RunStore store(fresh_dir("store_rotate"));
  store.create("seed: 1\n");
  EXPECT_FALSE(store.has_checkpoint());
  for (long long s : {100, 200, 300}) store.write_checkpoint(tiny_checkpoint(s), /*keep=*/2);
  EXPECT_TRUE(store.has_checkpoint());
  EXPECT_THROW(store.create("seed: 1\n"), Error);  // a run is never overwritten
  EXPECT_EQ(store.checkpoint_files(), (std::vector<std::string>{RunStore::checkpoint_name(200),
                                                                RunStore::checkpoint_name(300)}));
  EXPECT_EQ(read_file(store.path("graph.json")), "{\"step\": 300}");
  std::string path;
  EXPECT_EQ(store.read_checkpoint("", &path).step, 300);
  EXPECT_EQ(path, store.path("checkpoints/" + RunStore::checkpoint_name(300)));
  // the newest cut in half: the older one is read, the damaged file stays for inspection
  const std::string bytes = read_file(path);
  write_file_atomic(path, bytes.substr(0, bytes.size() / 2));
  EXPECT_EQ(store.read_checkpoint("", &path).step, 200);
  EXPECT_EQ(read_file(store.path("checkpoints/" + RunStore::checkpoint_name(300))).size(),
            bytes.size() / 2);
  // a checkpoint asked for by name is never swapped for another
  EXPECT_THROW(store.read_checkpoint(RunStore::checkpoint_name(300), nullptr), Error);
  EXPECT_NE(error_of([&] { store.read_checkpoint("ckpt_9.bin", nullptr); }).find("have: "),
            std::string::npos);
  // killed between a checkpoint's write and `latest`'s: the newest file that reads is used
  fs::remove(store.path("checkpoints/latest"));
  EXPECT_TRUE(store.has_checkpoint());
  EXPECT_EQ(store.read_checkpoint("", nullptr).step, 200);
}

TEST(RunLock, ASecondWriterIsRefusedWithTheHoldersPid) {
  const std::string dir = fresh_dir("lock");
  auto held = RunLock::acquire(dir);
  EXPECT_EQ(read_file(dir + "/.lock"), std::to_string(::getpid()) + "\n");
  // flock locks belong to open files, so a second acquire in this process conflicts as another
  // process's would
  const std::string e = error_of([&] { RunLock::acquire(dir); });
  EXPECT_NE(e.find("process " + std::to_string(::getpid())), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  const std::string waited = error_of([&] { RunLock::acquire(dir, 0.3); });
  EXPECT_NE(waited.find("--wait-lock"), std::string::npos) << waited;
  // a bounded wait gets the lock once the holder lets go
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    held.reset();
  });
  auto t0 = std::chrono::steady_clock::now();
  auto next = RunLock::acquire(dir, 30);
  release.join();
  EXPECT_NE(next, nullptr);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
}

// A run killed before its first checkpoint (here: its constructor ran, a partial row was cut
// short) starts again from step 0 with its config.yaml and finishes.
TEST(Trainer, AResumeWithoutACheckpointStartsAgainFromStepZero) {
  pin_compute_threads();
  RunConfig c = tiny_config();
  c.train.total_steps = 800;
  const std::string a = fresh_dir("restart_straight"), b = fresh_dir("restart_killed");
  { start_run(c, a)->run(); }
  { start_run(c, b); }
  append_line(b + "/metrics.csv", "400,1,0.5");
  auto t = resume_run(b);
  EXPECT_EQ(t->steps(), 0);
  EXPECT_EQ(t->config().train.total_steps, 800);
  EXPECT_EQ(t->run().steps, 800);
  EXPECT_EQ(learning_rows(a), learning_rows(b));
  EXPECT_EQ(tensorboard_rows(a), tensorboard_rows(b));
}

}  // namespace
}  // namespace dgrl
