// The evaluation protocol a reviewer needs: an evaluation stream disjoint from training seeds
// (and another one on request), episodes that start from the same high-level state unless
// adaptation is asked for and labelled, and HRAC's end-of-episode update schedule.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "agent/trainer.h"
#include "core/error.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  std::string d = (fs::temp_directory_path() / ("dgrl_eval_test_" + name)).string();
  fs::remove_all(d);
  return d;
}

RunConfig tiny_config() {
  RunConfig c;
  c.env = "pointmaze-u";
  c.seed = 7;
  c.high_level = "graph";
  c.train.total_steps = 800;
  c.train.warmup_steps = 300;
  c.train.eval_interval = 800;
  c.train.eval_episodes = 1;
  c.train.final_eval_episodes = 1;
  c.train.checkpoint_interval = 800;
  c.train.graph_interval = 300;
  c.low.td3.hidden = {32, 32};
  c.low.td3.batch_size = 32;
  c.low.vq.hidden = {16};
  c.low.vq.codes = 8;
  c.planner.min_nodes = 2;
  c.replay.capacity = 20000;
  return c;
}

// One tiny trained run shared by the tests below (trained once per process).
const std::string& trained_run() {
  static const std::string dir = [] {
    pin_compute_threads();
    std::string d = fresh_dir("run");
    RunConfig c = tiny_config();
    c.planner.prune_after = 1;
    c.planner.stuck_steps = 5;
    Trainer(c, d).run();
    return d;
  }();
  return dir;
}

TEST(Evaluation, TheDefaultStreamIsDisjointFromTrainingSeedsAndAnotherCanBeChosen) {
  auto t = Trainer::open(trained_run());
  std::vector<EpisodeTrace> a, b, c;
  EvalResult ra = t->evaluate("none", 3, &a);
  EXPECT_EQ(ra.eval_seed, kEvalSeedOffset + 7);
  EvalOptions other;
  other.seed = 12345;
  EvalResult rb = t->evaluate("none", 3, &b, {}, other);
  EXPECT_EQ(rb.eval_seed, 12345);
  t->evaluate("none", 3, &c, {}, other);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  // pointmaze-u's evaluation start is noisy: another stream starts elsewhere, the same stream
  // at the same place
  EXPECT_NE(a[0].start, b[0].start);
  EXPECT_EQ(b[0].start, c[0].start);
  EXPECT_EQ(b[2].achieved, c[2].achieved);
  const auto j = nlohmann::json::parse(rb.to_json());
  EXPECT_EQ(j.at("eval_seed"), 12345);
  EXPECT_EQ(j.at("adaptation"), false);
}

TEST(Evaluation, AdaptationIsLabelledAndChangesNothingWhenNothingIsPruned) {
  auto t = Trainer::open(trained_run());
  t->override_planner({"planner.prune_after=0"});
  EvalOptions adapt;
  adapt.adapt = true;
  std::vector<EpisodeTrace> fresh, carried;
  EvalResult f = t->evaluate("graph", 3, &fresh);
  EvalResult c = t->evaluate("graph", 3, &carried, {}, adapt);
  EXPECT_FALSE(f.adaptation);
  EXPECT_TRUE(c.adaptation);
  EXPECT_TRUE(nlohmann::json::parse(c.to_json()).at("adaptation").get<bool>());
  // without pruning a planner carries nothing from one episode to the next: the fresh planner
  // of every episode must then do exactly what the one long-lived planner does
  ASSERT_EQ(fresh.size(), carried.size());
  for (size_t i = 0; i < fresh.size(); ++i) {
    EXPECT_EQ(fresh[i].achieved, carried[i].achieved) << "episode " << i;
    EXPECT_EQ(fresh[i].plans, carried[i].plans) << "episode " << i;
  }
  EXPECT_EQ(f.searches, c.searches);
  EXPECT_EQ(f.replans_per_episode, c.replans_per_episode);
}

TEST(Evaluation, TrainingSeedsStayBelowTheEvaluationStreams) {
  EXPECT_NO_THROW(load_config("", {"seed=999999"}));
  const std::string e = error_of([] { load_config("", {"seed=1000000"}); });
  EXPECT_NE(e.find("seed"), std::string::npos) << e;
  EXPECT_NE(e.find("evaluation"), std::string::npos) << e;
  RunConfig c = load_config("", {"seed=3", "train.eval_seed=42"});
  EXPECT_EQ(eval_seed(c), 42);
}

TEST(Evaluation, ARunKnowsWhetherItsSeedChoseItsSettings) {
  RunConfig c = load_config("", {"seed=1", "tuning_seeds=[0, 1, 2]"});
  EXPECT_EQ(seed_role(c), "tuning");
  c.seed = 10;
  EXPECT_EQ(seed_role(c), "test");
  c.tuning_seeds.clear();
  EXPECT_EQ(seed_role(c), "unknown");
  // the resolved config keeps the list, empty or not
  RunConfig back = load_config("", {"tuning_seeds=[]"});
  EXPECT_TRUE(back.tuning_seeds.empty());
  EXPECT_NE(config_to_yaml(load_config("", {"tuning_seeds=0,4"})).find("tuning_seeds: 0,4"),
            std::string::npos);
}

// HRAC's train.py trains the controller at the end of each episode, once per step of it.
TEST(Evaluation, EpisodeScheduleUpdatesOncePerStepAtEachEpisodesEnd) {
  pin_compute_threads();
  RunConfig c = tiny_config();
  c.high_level = "none";
  c.train.total_steps = 600;
  c.train.warmup_steps = 0;
  c.train.updates_per_step = 1;
  c.train.update_schedule = "episode";
  c.train.eval_interval = 600;
  c.train.checkpoint_interval = 600;
  std::string d = fresh_dir("episode_schedule");
  Trainer t(c, d);
  t.run();
  EXPECT_EQ(t.agent().updates(), 600);
}

}  // namespace
}  // namespace dgrl
