// Trainer: the loop over its parts, end to end on tiny real runs (MuJoCo point maze, libtorch
// TD3, goal graph): a complete run directory, resume after an interruption reproducing an
// uninterrupted run exactly (for each learner and high level), and the NaN/Inf guard.
#include "agent/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <nlohmann/json.hpp>

#include "core/build_info.h"
#include "core/error.h"
#include "core/fs.h"
#include "fixtures.h"
#include "learning/threads.h"
#include "test_util.h"
#include "tuning/machine.h"

namespace dgrl {
namespace {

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
  { sa = start_run(tiny_config(), a)->run(); }
  {
    auto t = start_run(tiny_config(), b);
    RunSummary partial = t->run(/*stop_after_steps=*/500);
    EXPECT_TRUE(partial.stopped);
    EXPECT_LT(partial.steps, 1200);
  }
  { sb = resume_run(b)->run(); }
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
    EXPECT_EQ(ta->quantizer().encode(sg.goal.data()), tb->quantizer().encode(sg.goal.data()));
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
  c.train.on_nonfinite = NonFiniteAction::kRollback;
  RunSummary s = start_run(c, dir)->run();
  EXPECT_EQ(s.steps, 1200);
  std::string log = read_file(dir + "/guard.log");
  EXPECT_NE(log.find("rolled back to the checkpoint at step"), std::string::npos) << log;
  EXPECT_NE(log.find("rollback 1 of 3"), std::string::npos) << log;
  auto [rows, increasing] = metric_steps(dir);
  EXPECT_EQ(rows, 3);  // evals at 400, 800, 1200: the rolled-back stretch is logged once
  EXPECT_TRUE(increasing);
  EXPECT_EQ(tensorboard_rows(dir).size(), 3u);  // and so is the TensorBoard file
}

TEST(Trainer, RollbackWithoutACheckpointStops) {
  pin_compute_threads();
  std::string dir = fresh_dir("nan_early");
  RunConfig c = tiny_config();
  c.train.fault_nan_step = 100;  // before the first checkpoint
  c.train.on_nonfinite = NonFiniteAction::kRollback;
  try {
    Trainer(c, dir).run();
    FAIL() << "no RunStopped";
  } catch (const RunStopped& e) {
    EXPECT_NE(std::string(e.what()).find("no checkpoint to roll back to"), std::string::npos)
        << e.what();
  }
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
  // the manager is the learned high level's own, reached through the trainer's one high level
  const auto* la = dynamic_cast<const LearnedController*>(&ta->high_level());
  const auto* lb = dynamic_cast<const LearnedController*>(&tb->high_level());
  ASSERT_NE(la, nullptr);
  ASSERT_NE(lb, nullptr);
  const HRACManager& ma = la->manager();
  EXPECT_GT(ma.transitions(), 1200 / 5 - 10);  // one per k steps (partials included)
  EXPECT_TRUE(ma.adjacency_trained());         // 1200 states > adj_interval
  EXPECT_GT(ma.updates(), 0);
  double obs[4] = {1, 2, 0, 0}, goal[2] = {0, 8};
  EXPECT_EQ(ma.propose(obs, goal, nullptr), lb->manager().propose(obs, goal, nullptr));
  // the same low level under each high level
  for (const char* hl : {"learned", "graph", "none"}) {
    EvalResult r = ta->evaluate(hl, 2);
    EXPECT_EQ(r.high_level, hl);
    EXPECT_EQ(r.episodes, 2);
  }
  // RIS's high level reports a RIS learner's subgoal policy, which a TD3 low level lacks
  const std::string ris = error_of([&] { ta->evaluate("ris", 1); });
  EXPECT_NE(ris.find("high level 'ris'"), std::string::npos) << ris;
  EXPECT_EQ(ris.find('\n'), std::string::npos) << ris;
  // a run trained with the graph planner has no learned high level to evaluate
  std::string g = fresh_dir("graph_only");
  { Trainer(tiny_config(), g).run(); }
  EXPECT_THROW(Trainer::open(g)->evaluate("learned", 1), Error);
}

TEST(Trainer, SacAndRisLearnersTrainResumeAndEvaluate) {
  pin_compute_threads();
  for (const char* algo : {"sac", "ris"}) {
    RunConfig c = tiny_config();
    c.low.algo = parse_enum(low_level_algos(), "low.algo", algo);
    // RIS trains under its own high level (the goal, with pi_H's subgoals reported), SAC flat
    c.high_level = c.low.algo == LowLevelAlgo::kRIS ? HighLevelKind::kRIS : HighLevelKind::kNone;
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
    auto t = Trainer::open(a);
    EXPECT_STREQ(enum_name(low_level_algos(), t->agent().settings().algo), algo);
    EXPECT_EQ(t->high_level().kind(), c.high_level);
    if (c.high_level == HighLevelKind::kRIS) {
      // the ris high level chases the goal as the flat one does: the same episodes
      const EvalResult r = t->evaluate("ris", 2), f = t->evaluate("none", 2);
      EXPECT_EQ(r.high_level, "ris");
      EXPECT_EQ(r.mean_final_distance, f.mean_final_distance);
      EXPECT_EQ(r.mean_steps, f.mean_steps);
    }
  }
}

// A stop request (what `dgrl train` sets on SIGTERM/SIGUSR1) ends the episode under way, writes a
// checkpoint and returns; the resumed run finishes with the metrics of an uninterrupted one.
TEST(Trainer, AStopRequestCheckpointsAfterTheEpisodeAndResumesExactly) {
  pin_compute_threads();
  const RunConfig c = tiny_config();
  std::string a = fresh_dir("stop_straight"), b = fresh_dir("stop_requested");
  { start_run(c, a)->run(); }
  volatile std::sig_atomic_t stop = 0;
  {
    auto t = start_run(c, b);
    t->run(/*stop_after_steps=*/350);  // past the warm-up, so that updates have begun
    stop = 1;
  }
  {
    auto t = resume_run(b);
    t->stop_on(&stop);
    RunSummary s = t->run();
    EXPECT_TRUE(s.stopped);
    EXPECT_LT(s.steps, 1200);
    EXPECT_EQ(t->steps(), s.steps);
  }
  EXPECT_FALSE(file_exists(b + "/final_eval.json"));
  EXPECT_GT(Trainer::open(b)->steps(), 350);  // checkpointed where it stopped
  RunSummary done = resume_run(b)->run();
  EXPECT_FALSE(done.stopped);
  EXPECT_EQ(done.steps, 1200);
  EXPECT_EQ(learning_rows(a), learning_rows(b));
  EXPECT_EQ(tensorboard_rows(a), tensorboard_rows(b));
}

// Two compute threads run the twin critics side by side; each product stays on one thread, so
// the run learns exactly what one thread's does, with the bottleneck and without.
TEST(Trainer, TwoComputeThreadsGiveOneThreadsNumbers) {
  for (bool bottleneck : {true, false}) {
    RunConfig c = tiny_config();
    c.low.bottleneck = bottleneck;
    c.train.threads = 2;
    const std::string tag = bottleneck ? "_vq" : "_raw";
    std::string a = fresh_dir("threads2_a" + tag), b = fresh_dir("threads1" + tag);
    { start_run(c, a)->run(); }
    EXPECT_EQ(compute_threads(), 2);  // the run set them
    c.train.threads = 1;
    { start_run(c, b)->run(); }
    EXPECT_EQ(compute_threads(), 1);  // each run sets its own count
    EXPECT_GT(learning_rows(a).size(), 2u);
    EXPECT_EQ(learning_rows(a), learning_rows(b)) << "bottleneck " << bottleneck;
  }
  EXPECT_THROW(set_compute_threads(0), Error);
  EXPECT_THROW(set_compute_threads(3), Error);
}

}  // namespace
}  // namespace dgrl
