// The Ant tasks' protocols: rewards, success, resets, truncation, determinism and option errors.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <memory>
#include <string>

#include "ant_test_util.h"
#include "core/rng.h"
#include "envs/ant_maze.h"
#include "envs/ant_tasks.h"
#include "envs/registry.h"
#include "test_util.h"

namespace dgrl {
namespace {

TEST(AntMaze, DenseRewardAndSuccessFollowHrac) {
  auto env = ant("antmaze");
  EXPECT_FALSE(env->spec().sparse_reward);
  EXPECT_EQ(env->spec().success_threshold, 5.0);
  EXPECT_EQ(env->spec().max_episode_steps, 500);
  GoalObs o = env->reset(4, ResetMode::kEval);
  EXPECT_EQ(o.desired_goal, (Vec{0.0, 16.0}));
  // far: dense -distance, no success
  StepResult s = env->step(Vec(8, 0.0));
  EXPECT_DOUBLE_EQ(s.reward, -s.info.distance);
  EXPECT_GT(s.info.distance, 10.0);
  EXPECT_FALSE(s.info.is_success);
  EXPECT_FALSE(s.terminated);
  // inside the goal cell, 3 m from the goal: success, terminated, reward still -distance
  teleport(*env, 3.0, 16.0);
  s = env->step(Vec(8, 0.0));
  EXPECT_NEAR(s.info.distance,
              std::hypot(s.obs.achieved_goal[0] - 0.0, s.obs.achieved_goal[1] - 16.0), 1e-12);
  EXPECT_LT(s.info.distance, 5.0);
  EXPECT_TRUE(s.info.is_success);
  EXPECT_TRUE(s.terminated);
  EXPECT_DOUBLE_EQ(s.reward, -s.info.distance);
}

TEST(AntMaze, DhrlProtocolIsSparseHalfMetre) {
  auto env = ant("antmaze", "dhrl");
  EXPECT_TRUE(env->spec().sparse_reward);
  EXPECT_EQ(env->spec().success_threshold, 0.5);
  EXPECT_EQ(env->spec().max_episode_steps, 600);
  EXPECT_NE(env->spec().protocol.find("protocol 'dhrl'"), std::string::npos);
  env->reset(4, ResetMode::kEval);
  teleport(*env, 3.0, 16.0);
  StepResult s = env->step(Vec(8, 0.0));
  EXPECT_FALSE(s.info.is_success);  // 3 m: a success under 'hrac', not under 'dhrl'
  EXPECT_EQ(s.reward, -1.0);
  teleport(*env, 0.2, 16.0);
  s = env->step(Vec(8, 0.0));
  EXPECT_LE(s.info.distance, 0.5);
  EXPECT_TRUE(s.info.is_success);
  EXPECT_TRUE(s.terminated);
  EXPECT_EQ(s.reward, 0.0);
}

TEST(AntMaze, SparseTaskRewardAtThresholdOne) {
  auto env = ant("antmaze-sparse");
  EXPECT_TRUE(env->spec().sparse_reward);
  EXPECT_EQ(env->spec().success_threshold, 1.0);
  GoalObs o = env->reset(3, ResetMode::kEval);
  EXPECT_EQ(o.desired_goal, (Vec{2.0, 9.0}));
  teleport(*env, 2.0, 8.3);  // just below the wall face at y = 9
  StepResult s = env->step(Vec(8, 0.0));
  EXPECT_LE(s.info.distance, 1.0);
  EXPECT_TRUE(s.info.is_success);
  EXPECT_EQ(s.reward, 0.0);
  teleport(*env, 6.0, 8.0);
  s = env->step(Vec(8, 0.0));
  EXPECT_FALSE(s.info.is_success);
  EXPECT_EQ(s.reward, -1.0);
}

TEST(AntMaze, SparseTaskStartsAtHracStartCells) {
  auto env = ant("antmaze-sparse");
  const MazeSpec& m = *env->maze();
  env->reset(8, ResetMode::kEval);
  int lower = 0;
  for (int e = 0; e < 300; ++e) {
    GoalObs o = env->reset(e % 2 ? ResetMode::kEval : ResetMode::kTrain);
    auto c = m.cell_of(o.observation[0], o.observation[1]);
    auto ctr = m.cell_center(c[0], c[1]);
    EXPECT_NEAR(o.observation[0], ctr[0], 1e-12);  // exactly a cell centre, as HRAC's set_xy
    EXPECT_NEAR(o.observation[1], ctr[1], 1e-12);
    EXPECT_FALSE(m.is_wall_cell(c[0], c[1]));
    EXPECT_FALSE(c[1] == 1 && (c[0] == 4 || c[0] == 5)) << "not one of HRAC's 'r' cells";
    EXPECT_EQ(o.desired_goal, (Vec{2.0, 9.0}));
    lower += c[0] <= 2;
  }
  EXPECT_GT(lower, 30);  // random starts: the first rows are not the only ones
  EXPECT_LT(lower, 200);
}

TEST(AntMaze, AntFallRewardIsThreeDimensional) {
  auto env = ant("antfall");
  GoalObs o = env->reset(1, ResetMode::kEval);
  EXPECT_EQ(o.desired_goal, (Vec{0.0, 27.0, 4.5}));
  EXPECT_EQ(env->spec().goal_dim, 3);
  EXPECT_EQ(env->spec().goal_low.size(), 3u);
  teleport(*env, 0.0, 25.0);  // goal cell (4, 1), on the platform
  StepResult s = env->step(Vec(8, 0.0));
  const double dz = s.obs.achieved_goal[2] - 4.5;
  EXPECT_NEAR(s.info.distance,
              std::sqrt(std::pow(s.obs.achieved_goal[0], 2) +
                        std::pow(s.obs.achieved_goal[1] - 27.0, 2) + dz * dz),
              1e-12);
  EXPECT_TRUE(s.info.is_success);
  EXPECT_DOUBLE_EQ(s.reward, -s.info.distance);
}

TEST(AntMaze, TruncatesAtEpisodeLength) {
  auto env = ant("antmaze-medium");
  EXPECT_EQ(env->spec().max_episode_steps, 1000);
  EXPECT_EQ(env->spec().success_threshold, 0.5);
  env->reset(1, ResetMode::kEval);
  for (int t = 1; t <= 1000; ++t) {
    StepResult s = env->step(Vec(8, 0.0));
    ASSERT_EQ(s.truncated, t == 1000) << "step " << t;
    ASSERT_FALSE(s.terminated);
  }
}

TEST(AntMaze, FlippedSaysTheAntLiesOnItsBack) {
  auto env = ant("antmaze");
  EXPECT_TRUE(env->spec().can_flip);
  env->reset(1, ResetMode::kEval);
  for (int t = 0; t < 20; ++t) ASSERT_FALSE(env->step(Vec(8, 0.0)).info.flipped) << "step " << t;
  // rolled half a turn about the x axis, lifted clear of the floor: on its back after landing
  mjData* d = env->data();
  d->qpos[3] = 0;
  d->qpos[4] = 1;
  d->qpos[5] = 0;
  d->qpos[6] = 0;
  teleport(*env, d->qpos[0], d->qpos[1], 1.0);
  StepResult s;
  for (int t = 0; t < 20; ++t) s = env->step(Vec(8, 0.0));
  EXPECT_TRUE(s.info.flipped);
  EXPECT_FALSE(s.terminated) << "HRAC's protocol goes on after a flip; only the logs count it";
  // a quarter turn about y leaves the torso's z axis level: not yet on its back (the test is a
  // sign, and |q| need not be 1)
  d->qpos[3] = 2;
  d->qpos[4] = 0;
  d->qpos[5] = 1.9;
  teleport(*env, d->qpos[0], d->qpos[1], 3.0);
  EXPECT_FALSE(env->step(Vec(8, 0.0)).info.flipped);
}

TEST(AntMaze, EvalResetsFollowTheProtocol) {
  {
    auto env = ant("antmaze");
    for (int e = 0; e < 10; ++e) {
      GoalObs o = e == 0 ? env->reset(2, ResetMode::kEval) : env->reset(ResetMode::kEval);
      EXPECT_LE(std::abs(o.observation[0]), 0.1);
      EXPECT_LE(std::abs(o.observation[1]), 0.1);
      EXPECT_EQ(o.desired_goal, (Vec{0.0, 16.0}));
      EXPECT_EQ(o.observation[29], 0.0);
    }
  }
  {
    // RIS test boxes
    auto env = ant("ant-pi");
    for (int e = 0; e < 10; ++e) {
      GoalObs o = e == 0 ? env->reset(2, ResetMode::kEval) : env->reset(ResetMode::kEval);
      EXPECT_GE(o.observation[0], -2.5);
      EXPECT_LE(o.observation[0], -2.0);
      EXPECT_GE(o.observation[1], 6.25);
      EXPECT_LE(o.observation[1], 6.75);
      EXPECT_GE(o.desired_goal[0], 2.0);
      EXPECT_LE(o.desired_goal[0], 2.5);
      EXPECT_GE(o.desired_goal[1], 6.25);
      EXPECT_LE(o.desired_goal[1], 6.75);
    }
  }
  {
    // OGBench giant: task 1 is (1, 1) -> (10, 14) = (0, 0) -> (52, 36); five tasks cycle
    auto env = ant("antmaze-giant");
    GoalObs o = env->reset(5, ResetMode::kEval);
    EXPECT_EQ(o.desired_goal, (Vec{52.0, 36.0}));
    for (int e = 1; e < 5; ++e) env->reset(ResetMode::kEval);
    o = env->reset(ResetMode::kEval);
    EXPECT_EQ(o.desired_goal, (Vec{52.0, 36.0}));
    EXPECT_NEAR(o.observation[0], 0.0, 0.1);
  }
  {
    auto env = ant("antmaze-complex");
    const Vec goals[4] = {{40, 8}, {16, 48}, {40, 48}, {16, 32}};
    for (int e = 0; e < 8; ++e) {
      GoalObs o = e == 0 ? env->reset(2, ResetMode::kEval) : env->reset(ResetMode::kEval);
      EXPECT_EQ(o.desired_goal, goals[e % 4]);
    }
    EXPECT_EQ(env->spec().max_episode_steps, 2000);
  }
}

TEST(AntMaze, TrainingResetsFollowTheProtocol) {
  {
    // HRAC AntMaze: start at (0, 0), goals uniform in [-4, 20]^2 (walls included)
    auto env = ant("antmaze");
    env->reset(3, ResetMode::kTrain);
    bool in_wall = false;
    for (int e = 0; e < 500; ++e) {
      GoalObs o = env->reset(ResetMode::kTrain);
      EXPECT_LE(std::abs(o.observation[0]), 0.1);
      ASSERT_GE(o.desired_goal[0], -4.0);
      ASSERT_LE(o.desired_goal[0], 20.0);
      ASSERT_GE(o.desired_goal[1], -4.0);
      ASSERT_LE(o.desired_goal[1], 20.0);
      in_wall = in_wall || !env->maze()->point_free(o.desired_goal[0], o.desired_goal[1]);
    }
    EXPECT_TRUE(in_wall);
  }
  for (const char* name : {"ant-u", "ant-s", "ant-omega", "antmaze-large"}) {
    // RIS / OGBench: uniform over free space with 0.75 clearance; RIS turns the start
    auto env = ant(name);
    const MazeSpec& m = *env->maze();
    env->reset(3, ResetMode::kTrain);
    bool turned = false;
    for (int e = 0; e < 300; ++e) {
      GoalObs o = env->reset(ResetMode::kTrain);
      ASSERT_TRUE(m.point_free(o.observation[0], o.observation[1], 0.75)) << name;
      ASSERT_TRUE(m.point_free(o.desired_goal[0], o.desired_goal[1], 0.75)) << name;
      turned = turned || std::abs(o.observation[6]) > 0.5;  // quaternion z: |yaw| > 60 deg
    }
    EXPECT_EQ(turned, std::string(name).rfind("ant-", 0) == 0) << name;
  }
}

std::vector<Vec> rollout(GoalEnv& env, uint64_t seed, int episodes, int steps, bool seeded) {
  return recorded_rollout(env, seed, episodes, steps, seeded, random_action);
}

TEST(AntMaze, SameSeedSameTrajectoryBitwise) {
  auto a = ant("ant-u"), b = ant("ant-u"), c = ant("ant-u");
  auto ta = rollout(*a, 42, 2, 100, true);
  auto tb = rollout(*b, 42, 2, 100, true);
  auto tc = rollout(*c, 43, 2, 100, true);
  ASSERT_EQ(ta.size(), tb.size());
  for (size_t i = 0; i < ta.size(); ++i) ASSERT_EQ(ta[i], tb[i]) << "row " << i;
  EXPECT_NE(ta[0], tc[0]);
  EXPECT_NE(ta[1], tc[1]);
  EXPECT_EQ(rollout(*a, 42, 2, 100, true), ta);  // reseeding reproduces it
}

TEST(AntMaze, RngStateRoundTrip) {
  auto env = ant("antmaze-large");
  rollout(*env, 5, 1, 10, true);
  env->reset(ResetMode::kEval);
  std::string s = env->rng_state();
  EXPECT_EQ(s.substr(s.rfind('|')), "|1");
  auto next = rollout(*env, 0, 2, 20, false);
  auto other = ant("antmaze-large");
  other->set_rng_state(s);
  EXPECT_EQ(rollout(*other, 0, 2, 20, false), next);
  EXPECT_NE(error_of([&] { env->set_rng_state("garbage"); }).find("rng state"), std::string::npos);
}

TEST(AntMaze, ActionsAreClippedAndChecked) {
  auto a = ant("antmaze"), b = ant("antmaze");
  a->reset(3, ResetMode::kEval);
  b->reset(3, ResetMode::kEval);
  for (int t = 0; t < 5; ++t) {
    StepResult ra = a->step(Vec{1, -1, 1, -1, 1, -1, 1, -1});
    StepResult rb = b->step(Vec{9, -9, 2, -3, 1e6, -1, 1, -1});
    ASSERT_EQ(ra.obs.observation, rb.obs.observation);
  }
  EXPECT_NE(error_of([&] { a->step({1.0}); }).find("action has 1 values, expected 8"),
            std::string::npos);
  Vec bad(8, 0.0);
  bad[3] = NAN;
  EXPECT_NE(error_of([&] { a->step(bad); }).find("action[3] is not finite"), std::string::npos);
  auto fresh = ant("antmaze");
  EXPECT_NE(error_of([&] { fresh->step(Vec(8, 0.0)); }).find("before reset"), std::string::npos);
}

TEST(AntMaze, VectorizedRewardMatchesGoalReward) {
  for (const char* name : {"antmaze", "antmaze-sparse", "antfall"}) {
    auto env = ant(name);
    const int g = env->spec().goal_dim, n = 32;
    Rng rng(3);
    std::vector<double> ach(static_cast<size_t>(g * n)), des(ach.size()), out(n);
    for (auto& v : ach) v = rng.uniform(-6, 6);
    for (auto& v : des) v = rng.uniform(-6, 6);
    env->compute_reward(ach.data(), des.data(), n, out.data());
    for (int i = 0; i < n; ++i)
      EXPECT_EQ(out[static_cast<size_t>(i)],
                goal_reward(env->spec(), &ach[static_cast<size_t>(g * i)],
                            &des[static_cast<size_t>(g * i)]));
  }
}

TEST(AntMaze, ProtocolOptionsAndErrors) {
  EXPECT_EQ(env_protocols("antmaze"), (std::vector<std::string>{"hrac", "dhrl"}));
  EXPECT_EQ(env_protocols("antmaze-complex"), (std::vector<std::string>{"dhrl", "dhrl-success5"}));
  EXPECT_TRUE(env_protocols("pointmaze-large").empty());
  EnvOptions o;
  o.protocol = "ris";
  EXPECT_EQ(error_of([&] { make_env("antmaze", o); }),
            "antmaze: unknown protocol 'ris' (valid: hrac, dhrl; empty = hrac)");
  EXPECT_NE(error_of([&] { make_env("pointmaze-large", o); }).find("single protocol"),
            std::string::npos);
  o.protocol = "dhrl-success5";
  EXPECT_EQ(make_env("antmaze-complex", o)->spec().success_threshold, 5.0);
  // a protocol goal inside a wall is refused, naming the task and the task index
  MazeSpec m = load_maze(std::string(DGRL_SOURCE_DIR) + "/configs/mazes/antmaze.yaml");
  AntTaskSetup s = ant_task_setup("antmaze", "", m);
  s.protocol.eval_tasks[0].goal_low = s.protocol.eval_tasks[0].goal_high = {40.0, 40.0};
  EXPECT_NE(error_of([&] {
              AntMazeEnv e(m, s.extras, s.protocol);
            }).find("antmaze (protocol 'hrac'): eval task 0 goal (40, 40) is inside a wall"),
            std::string::npos);
  // a block on a wall cell
  AntTaskSetup p = ant_task_setup("antmaze", "", m);
  p.extras.blocks = {{{{0, 0}}, true, false, false}};
  EXPECT_NE(error_of([&] { AntMazeEnv e(m, p.extras, p.protocol); }).find("block 0 cell (0, 0)"),
            std::string::npos);
}

TEST(AntMaze, MovedEnvKeepsWorking) {
  MazeSpec m = load_maze(std::string(DGRL_SOURCE_DIR) + "/configs/mazes/antmaze.yaml");
  AntTaskSetup s = ant_task_setup("antmaze", "", m);
  AntMazeEnv a(m, s.extras, s.protocol);
  a.reset(4, ResetMode::kTrain);
  a.step(Vec(8, 0.1));
  AntMazeEnv b = std::move(a);
  EXPECT_EQ(b.step(Vec(8, 0.1)).obs.observation.size(), 30u);
}

}  // namespace
}  // namespace dgrl
