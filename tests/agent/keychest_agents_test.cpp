// The KeyChest agents through the trainer (configs/keychest_*.yaml in miniature): HRAC's
// learned high level over the DQN low level and over HRAC's own on-policy A2C, each with and
// without the DGRL bottleneck, and the goal-graph planner over the codes. Each short seeded run
// gives the same numbers twice, resumes exactly, and acts with valid action indices under every
// high level.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fixtures.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

RunConfig tiny_keychest(HighLevelKind high_level, bool bottleneck, LowLevelAlgo algo) {
  RunConfig c = high_level == HighLevelKind::kLearned ? tiny_learned_config() : tiny_config();
  c.env = "keychest";
  c.seed = 3;
  c.high_level = high_level;
  c.low.algo = algo;
  if (algo == LowLevelAlgo::kA2C) {  // HRAC's discrete agent: once per episode, sampled actions
    c.train.update_schedule = UpdateScheduleKind::kEpisode;
    c.train.eval_stochastic = true;
  }
  c.low.bottleneck = bottleneck;
  c.low.dqn.epsilon = 0.2;
  c.train.total_steps = 1600;
  c.train.warmup_steps = 300;
  c.train.random_eps = 0;
  c.train.eval_interval = 800;
  c.train.checkpoint_interval = 800;
  c.train.graph_interval = 400;
  if (high_level == HighLevelKind::kLearned) {
    c.hrac.correction = false;  // HRAC's discrete agent has none
    c.hrac.scale = 10;
    c.hrac.scale_extra = 1;
  }
  return c;
}

TEST(KeyChestAgents, EachTrainsTheSameTwiceResumesAndActsWithIndices) {
  pin_compute_threads();
  struct Case {
    const char* name;
    HighLevelKind hl;
    bool bottleneck;
    LowLevelAlgo algo;
  };
  const LowLevelAlgo dqn = LowLevelAlgo::kDQN, a2c = LowLevelAlgo::kA2C;
  for (const Case& k : {Case{"hrac", HighLevelKind::kLearned, false, dqn},
                        Case{"dgrl_hrac", HighLevelKind::kLearned, true, dqn},
                        Case{"graph", HighLevelKind::kGraph, true, dqn},
                        Case{"hrac_a2c", HighLevelKind::kLearned, false, a2c},
                        Case{"dgrl_hrac_a2c", HighLevelKind::kLearned, true, a2c}}) {
    const RunConfig c = tiny_keychest(k.hl, k.bottleneck, k.algo);
    const std::string a = fresh_dir(std::string("keychest_") + k.name),
                      b = fresh_dir(std::string("keychest_") + k.name + "_again"),
                      r = fresh_dir(std::string("keychest_") + k.name + "_resumed");
    const RunSummary sa = Trainer(c, a).run(), sb = Trainer(c, b).run();
    EXPECT_EQ(sa.steps, 1600) << k.name;
    EXPECT_EQ(learning_rows(a), learning_rows(b)) << k.name;
    EXPECT_GT(learning_rows(a).size(), 2u) << k.name;
    EXPECT_EQ(sa.final_eval.success_rate, sb.final_eval.success_rate) << k.name;
    EXPECT_EQ(sa.final_eval.mean_return, sb.final_eval.mean_return) << k.name;
    EXPECT_EQ(sa.final_eval.mean_steps, sb.final_eval.mean_steps) << k.name;
    {
      Trainer t(c, r);
      t.run(/*stop_after_steps=*/700);
    }
    const RunSummary sr = Trainer::resume(r)->run();
    EXPECT_EQ(learning_rows(a), learning_rows(r)) << k.name;
    EXPECT_EQ(sa.final_eval.mean_return, sr.final_eval.mean_return) << k.name;

    auto t = Trainer::open(a);
    EXPECT_EQ(t->agent().settings().algo, k.algo);
    EXPECT_GT(t->agent().updates(), 0) << k.name;
    const double obs[3] = {11, 7, 0};
    Subgoal sg;
    sg.goal = {6, 1, 1};
    double act = -1;
    t->agent().act(obs, sg, &act);
    EXPECT_EQ(act, std::floor(act));
    EXPECT_GE(act, 0);
    EXPECT_LT(act, 4);
    // the same low level under the other high levels (the graph is built in every run)
    for (const char* hl : {"graph", "none"}) {
      const EvalResult e = t->evaluate(hl, 2);
      EXPECT_EQ(e.episodes, 2) << k.name << " " << hl;
      EXPECT_GE(e.mean_return, 0) << k.name << " " << hl;  // KeyChest's rewards are 0, +1, +5
    }
  }
}

}  // namespace
}  // namespace dgrl
