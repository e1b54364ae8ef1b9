#include "envs/vec_env.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "envs/point_maze.h"
#include "envs/registry.h"
#include "test_util.h"

namespace dgrl {
namespace {

// Short point-maze episodes, so that auto resets happen often.
EnvFactory short_point_mazes() {
  return [](int) -> std::unique_ptr<GoalEnv> {
    PointMazeProtocol p;
    p.name = "vec-u";
    p.max_episode_steps = 7;
    p.eval_tasks = {{{{0, 0}}, {{0, 8}}}};
    return std::make_unique<PointMazeEnv>(
        load_maze(std::string(DGRL_SOURCE_DIR) + "/configs/mazes/pointmaze-u.yaml"), p);
  };
}

// Everything a run of `steps` vectorized steps under seeded random actions returns, flattened.
std::vector<Vec> vec_rollout(VecEnv& v, uint64_t seed, int steps) {
  std::vector<Vec> out;
  for (const GoalObs& o : v.reset(seed, ResetMode::kTrain)) {
    out.push_back(o.observation);
    out.push_back(o.desired_goal);
  }
  Rng act(7);
  const int a = v.spec().act_dim;
  std::vector<double> actions(static_cast<size_t>(v.num_envs() * a));
  for (int t = 0; t < steps; ++t) {
    for (auto& x : actions) x = act.uniform(-1, 1);
    for (const VecStep& s : v.step(actions)) {
      out.push_back(s.result.obs.observation);
      out.push_back({s.result.reward, double(s.result.terminated), double(s.result.truncated),
                     double(s.reset)});
      if (s.reset) {
        out.push_back(s.reset_obs.observation);
        out.push_back(s.reset_obs.desired_goal);
      }
    }
  }
  return out;
}

TEST(VecEnv, CopiesAreSeededLikeSingleEnvs) {
  VecEnvSettings s;
  s.num_envs = 3;
  s.num_threads = 2;
  VecEnv v("antmaze", {}, s);
  EXPECT_EQ(v.num_envs(), 3);
  EXPECT_EQ(v.num_threads(), 2);
  auto obs = v.reset(42, ResetMode::kTrain);
  ASSERT_EQ(obs.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    auto single = make_env("antmaze");
    GoalObs o = single->reset(VecEnv::env_seed(42, i), ResetMode::kTrain);
    EXPECT_EQ(obs[static_cast<size_t>(i)].observation, o.observation) << i;
    EXPECT_EQ(obs[static_cast<size_t>(i)].desired_goal, o.desired_goal) << i;
  }
  EXPECT_NE(obs[0].desired_goal, obs[1].desired_goal);  // each copy has its own stream
  EXPECT_NE(VecEnv::env_seed(42, 0), VecEnv::env_seed(43, 0));
}

TEST(VecEnv, OneAndTwoThreadsGiveIdenticalTrajectories) {
  VecEnvSettings s;
  s.num_envs = 5;
  s.num_threads = 1;
  VecEnv one(short_point_mazes(), s);
  s.num_threads = 2;
  VecEnv two(short_point_mazes(), s);
  s.num_threads = 8;  // more threads than copies: clamped
  VecEnv many(short_point_mazes(), s);
  EXPECT_EQ(many.num_threads(), 5);
  auto a = vec_rollout(one, 9, 60);
  auto b = vec_rollout(two, 9, 60);
  auto c = vec_rollout(many, 9, 60);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "row " << i;  // bitwise
  EXPECT_EQ(a, c);
  EXPECT_NE(a, vec_rollout(one, 10, 60));  // another seed, another run
  EXPECT_EQ(a, vec_rollout(two, 9, 60));   // reseeding reproduces it
}

TEST(VecEnv, AntCopiesMatchAcrossThreadCounts) {
  VecEnvSettings s;
  s.num_envs = 2;
  s.num_threads = 1;
  VecEnv one("antpush", {}, s);
  s.num_threads = 2;
  VecEnv two("antpush", {}, s);
  EXPECT_EQ(vec_rollout(one, 3, 40), vec_rollout(two, 3, 40));
}

TEST(VecEnv, AutoResetStartsTheNextEpisode) {
  VecEnvSettings s;
  s.num_envs = 2;
  s.num_threads = 2;
  VecEnv v(short_point_mazes(), s);
  v.reset(1, ResetMode::kEval);
  std::vector<double> zero(4, 0.0);
  for (int t = 1; t <= 7; ++t) {
    const auto& r = v.step(zero);
    for (const VecStep& k : r) {
      ASSERT_EQ(k.reset, t == 7);
      ASSERT_EQ(k.result.truncated, t == 7);
      if (k.reset) {
        // eval mode is kept: the next episode starts at the eval start again
        EXPECT_EQ(k.reset_obs.desired_goal, (Vec{0.0, 8.0}));
        EXPECT_EQ(&k.next_obs(), &k.reset_obs);
      } else {
        EXPECT_EQ(&k.next_obs(), &k.result.obs);
      }
    }
  }
  // without auto reset the copies keep their finished episodes for the caller to reset
  s.auto_reset = false;
  VecEnv manual(short_point_mazes(), s);
  manual.reset(1, ResetMode::kTrain);
  for (int t = 0; t < 9; ++t)
    for (const VecStep& k : manual.step(zero)) EXPECT_FALSE(k.reset);
}

TEST(VecEnv, ErrorsAreReported) {
  VecEnvSettings s;
  s.num_envs = 3;
  s.num_threads = 2;
  VecEnv v(short_point_mazes(), s);
  EXPECT_EQ(error_of([&] { v.step(std::vector<double>(5, 0.0)); }),
            "VecEnv: step got 5 action values, expected 3 copies x 2");
  // a copy's own error (here: stepping before any reset) reaches the caller
  EXPECT_NE(error_of([&] { v.step(std::vector<double>(6, 0.0)); }).find("before reset"),
            std::string::npos);
  v.reset(1, ResetMode::kTrain);
  std::vector<double> bad(6, 0.0);
  bad[5] = NAN;  // copy 2, stepped by the worker thread
  EXPECT_NE(error_of([&] { v.step(bad); }).find("action[1] is not finite"), std::string::npos);
  // the pool still works afterwards
  EXPECT_EQ(v.step(std::vector<double>(6, 0.0)).size(), 3u);

  s.num_envs = 0;
  EXPECT_NE(error_of([&] { VecEnv bad_n(short_point_mazes(), s); }).find("num_envs must be >= 1"),
            std::string::npos);
  s.num_envs = 2;
  s.num_threads = 0;
  EXPECT_NE(error_of([&] { VecEnv bad_t(short_point_mazes(), s); }).find("num_threads"),
            std::string::npos);
  s.num_threads = 1;
  EXPECT_NE(error_of([&] {
              VecEnv null_env([](int) { return nullptr; }, s);
            }).find("returned no env for copy 0"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              VecEnv mixed([](int i) { return make_env(i == 0 ? "pointmaze-u" : "antmaze"); }, s);
            }).find("copy 1 ('antmaze') has other dimensions"),
            std::string::npos);
}

}  // namespace
}  // namespace dgrl
