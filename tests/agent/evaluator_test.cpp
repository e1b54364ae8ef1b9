// The evaluation protocol a reviewer needs: an evaluation stream disjoint from training seeds
// (and another one on request), episodes that start from the same high-level state unless
// adaptation is asked for and labelled, other named protocols of a task, and flips counted.
#include "agent/evaluator.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/fs.h"
#include "fixtures.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

// shorter than tiny_config(): one evaluation, at the end
RunConfig tiny_eval_config() {
  RunConfig c = tiny_config();
  c.train.total_steps = 800;
  c.train.eval_interval = 800;
  c.train.eval_episodes = 1;
  c.train.final_eval_episodes = 1;
  c.train.checkpoint_interval = 800;
  return c;
}

// One tiny trained run shared by the tests below (trained once per process).
const std::string& trained_run() {
  static const std::string dir = [] {
    pin_compute_threads();
    // the process's own: ctest -j runs each test in a process of its own
    std::string d = fresh_dir("run" + std::to_string(getpid()), "dgrl_eval_test_");
    RunConfig c = tiny_eval_config();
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

TEST(Trainer, EvaluatesUnderAnotherNamedProtocolOfTheTask) {
  pin_compute_threads();
  std::string dir = fresh_dir("ant_protocols");
  RunConfig c = tiny_eval_config();
  c.env = "antmaze";
  c.env_protocol = "hrac";
  c.train.total_steps = 400;
  c.train.warmup_steps = 200;
  c.train.eval_interval = 400;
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

}  // namespace
}  // namespace dgrl
