#include "envs/point_maze.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <set>
#include <string>

#include "core/error.h"
#include "core/rng.h"
#include "envs/registry.h"
#include "test_util.h"

namespace dgrl {
namespace {

std::string maze_path(const std::string& name) {
  return std::string(DGRL_SOURCE_DIR) + "/configs/mazes/" + name + ".yaml";
}

// A U-maze env built directly, so tests can vary the protocol.
PointMazeEnv u_env(int max_steps = 300, bool sparse = true) {
  PointMazeProtocol p;
  p.name = "test-u";
  p.max_episode_steps = max_steps;
  p.sparse_reward = sparse;
  p.eval_tasks = {{{{0, 0}}, {{0, 8}}}};
  return PointMazeEnv(load_maze(maze_path("pointmaze-u")), p);
}

TEST(PointMaze, GeneratedMjcfLoads) {
  PointMazeEnv env = u_env();
  std::string xml = env.mjcf();
  EXPECT_NE(xml.find("<option timestep=\"0.01\" integrator=\"Euler\"/>"), std::string::npos);
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  ASSERT_EQ(mj_makeEmptyFileVFS(vfs.get(), "m.xml", static_cast<int>(xml.size())), 0);
  std::copy(xml.begin(), xml.end(), static_cast<char*>(vfs->filedata[0]));
  char err[1000] = {0};
  mjModel* m = mj_loadXML("m.xml", vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  ASSERT_NE(m, nullptr) << err;
  EXPECT_EQ(m->nq, 2);
  EXPECT_EQ(m->nv, 2);
  EXPECT_EQ(m->nu, 2);
  int boxes = 0;
  for (int g = 0; g < m->ngeom; ++g) boxes += m->geom_type[g] == mjGEOM_BOX;
  EXPECT_EQ(boxes, static_cast<int>(env.maze()->wall_rects().size()));
  EXPECT_EQ(m->ngeom, boxes + 2);  // floor and point
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  mj_deleteModel(m);
}

TEST(PointMaze, SpecDescribesTask) {
  PointMazeEnv env = u_env();
  const EnvSpec& s = env.spec();
  EXPECT_EQ(s.name, "test-u");
  EXPECT_EQ(s.obs_dim, 4);
  EXPECT_EQ(s.goal_dim, 2);
  EXPECT_EQ(s.act_dim, 2);
  // U-maze bounds are [-6, 14]^2
  EXPECT_EQ(s.obs_offset, (Vec{4, 4, 0, 0}));
  EXPECT_EQ(s.obs_scale, (Vec{10, 10, 3, 3}));
  EXPECT_EQ(s.goal_low, (Vec{-6, -6}));
  EXPECT_EQ(s.goal_high, (Vec{14, 14}));
  EXPECT_EQ(s.max_episode_steps, 300);
  EXPECT_EQ(s.success_threshold, 0.5);
  EXPECT_TRUE(s.sparse_reward);
  EXPECT_EQ(s.protocol.find('\n'), std::string::npos);
  EXPECT_NE(s.protocol.find("<= 0.5"), std::string::npos) << s.protocol;
  EXPECT_NE(s.protocol.find("300 steps"), std::string::npos) << s.protocol;
  EXPECT_NE(s.protocol.find("goal (0, 8)"), std::string::npos) << s.protocol;
  EXPECT_DOUBLE_EQ(env.dt(), 0.05);
}

TEST(PointMaze, WallsStopThePoint) {
  PointMazeEnv env = u_env();
  env.reset(1, ResetMode::kEval);
  // left wall face at x = -2; the sphere's surface may sink in only a little
  for (int t = 0; t < 100; ++t) {
    StepResult r = env.step({-1.0, 0.0});
    ASSERT_GT(r.obs.observation[0], -2 + 0.25 - 0.05) << "step " << t;
  }
  // bottom wall face at y = -2, pushing diagonally: slides into the corner and stays out
  for (int t = 0; t < 100; ++t) {
    StepResult r = env.step({-1.0, -1.0});
    ASSERT_GT(r.obs.observation[0], -2 + 0.25 - 0.05) << "step " << t;
    ASSERT_GT(r.obs.observation[1], -2 + 0.25 - 0.05) << "step " << t;
  }
  // top face at y = 2 (wall cell (2, 1)) at full speed
  for (int t = 0; t < 100; ++t) {
    StepResult r = env.step({0.0, 1.0});
    ASSERT_LT(r.obs.observation[1], 2 - 0.25 + 0.05) << "step " << t;
  }
}

TEST(PointMaze, PushRightMovesAtAboutThreeMetresPerSecond) {
  PointMazeEnv env = u_env();
  GoalObs o = env.reset(2, ResetMode::kEval);
  double x0 = o.observation[0];
  StepResult r;
  for (int t = 0; t < 6; ++t) r = env.step({1.0, 0.0});  // 0.3 s
  EXPECT_GT(r.obs.observation[2], 0.7 * 3.0);
  for (int t = 0; t < 14; ++t) r = env.step({1.0, 0.0});  // 1 s in all
  EXPECT_GT(r.obs.observation[0], x0 + 2.0);
  EXPECT_NEAR(r.obs.observation[2], 3.0, 0.1);
  EXPECT_NEAR(r.obs.observation[1], o.observation[1], 1e-9);  // no sideways drift
  EXPECT_EQ(r.obs.achieved_goal[0], r.obs.observation[0]);
  EXPECT_EQ(r.obs.achieved_goal[1], r.obs.observation[1]);
}

TEST(PointMaze, ActionsAreClippedAndChecked) {
  PointMazeEnv a = u_env(), b = u_env();
  a.reset(3, ResetMode::kEval);
  b.reset(3, ResetMode::kEval);
  for (int t = 0; t < 10; ++t) {
    StepResult ra = a.step({1.0, -1.0});
    StepResult rb = b.step({50.0, -7.0});
    ASSERT_EQ(ra.obs.observation, rb.obs.observation);
  }
  EXPECT_NE(error_of([&] { a.step({1.0}); }).find("action has 1 values, expected 2"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              a.step({NAN, 0.0});
            }).find("action[0] is not finite"),
            std::string::npos);
  PointMazeEnv fresh = u_env();
  EXPECT_NE(error_of([&] { fresh.step({0.0, 0.0}); }).find("before reset"), std::string::npos);
}

std::vector<Vec> rollout(GoalEnv& env, uint64_t seed, int episodes, int steps, bool seeded) {
  return recorded_rollout(env, seed, episodes, steps, seeded, [](Rng& r) -> Vec {
    return {r.uniform(-1.5, 1.5), r.uniform(-1.5, 1.5)};
  });
}

TEST(PointMaze, SameSeedSameTrajectoryBitwise) {
  PointMazeEnv a = u_env(), b = u_env(), c = u_env();
  auto ta = rollout(a, 42, 3, 100, true);
  auto tb = rollout(b, 42, 3, 100, true);
  auto tc = rollout(c, 43, 3, 100, true);
  ASSERT_EQ(ta.size(), tb.size());
  for (size_t i = 0; i < ta.size(); ++i) ASSERT_EQ(ta[i], tb[i]) << "row " << i;  // exact
  EXPECT_NE(ta[0], tc[0]);                                                        // different start
  EXPECT_NE(ta[1], tc[1]);                                                        // different goal
  // reseeding the same env reproduces it too
  auto ta2 = rollout(a, 42, 3, 100, true);
  EXPECT_EQ(ta, ta2);
}

TEST(PointMaze, RngStateRoundTripReproducesNextEpisode) {
  PointMazeEnv env = u_env();
  rollout(env, 5, 2, 20, true);
  std::string s = env.rng_state();
  auto next = rollout(env, 0, 2, 50, false);
  env.set_rng_state(s);
  EXPECT_EQ(env.rng_state(), s);
  auto again = rollout(env, 0, 2, 50, false);
  EXPECT_EQ(next, again);
  // a fresh env restored from the state continues identically
  PointMazeEnv other = u_env();
  other.set_rng_state(s);
  EXPECT_EQ(rollout(other, 0, 2, 50, false), next);

  EXPECT_NE(error_of([&] { env.set_rng_state("garbage"); }).find("rng state"), std::string::npos);
  EXPECT_NE(
      error_of([&] { env.set_rng_state(s.substr(0, s.rfind('|')) + "|x"); }).find("eval counter"),
      std::string::npos);
}

TEST(PointMaze, RngStateIncludesEvalCounter) {
  auto env = make_env("pointmaze-large");
  env->reset(1, ResetMode::kEval);
  env->reset(ResetMode::kEval);  // task 1
  std::string s = env->rng_state();
  EXPECT_EQ(s.substr(s.rfind('|')), "|2");
  GoalObs next = env->reset(ResetMode::kEval);  // task 2
  env->reset(ResetMode::kEval);
  env->set_rng_state(s);
  GoalObs again = env->reset(ResetMode::kEval);
  EXPECT_EQ(next.desired_goal, again.desired_goal);
  EXPECT_EQ(next.observation, again.observation);
}

// Drives the point through the U with a waypoint controller: reward is -1 until the step that
// first comes within the threshold, which gives 0, success and termination.
TEST(PointMaze, SparseRewardAndSuccessAtThreshold) {
  auto env = make_env("pointmaze-u");
  GoalObs o = env->reset(7, ResetMode::kEval);
  const double wps[3][2] = {{8, 0}, {8, 8}, {0, 8}};
  int wp = 0;
  bool succeeded = false;
  for (int t = 0; t < 300 && !succeeded; ++t) {
    double x = o.observation[0], y = o.observation[1];
    if (wp < 2 && std::hypot(wps[wp][0] - x, wps[wp][1] - y) < 1.0) ++wp;
    Vec a = {(wps[wp][0] - x) - 0.3 * o.observation[2], (wps[wp][1] - y) - 0.3 * o.observation[3]};
    StepResult r = env->step(a);
    double d = std::hypot(r.obs.achieved_goal[0] - 0, r.obs.achieved_goal[1] - 8);
    EXPECT_DOUBLE_EQ(r.info.distance, d);
    EXPECT_EQ(r.info.is_success, d <= 0.5);
    EXPECT_EQ(r.terminated, r.info.is_success);
    EXPECT_EQ(r.reward, d <= 0.5 ? 0.0 : -1.0);
    EXPECT_FALSE(r.truncated);
    succeeded = r.info.is_success;
    o = r.obs;
  }
  EXPECT_TRUE(succeeded) << "the U-maze eval goal should be reachable within 300 steps";
}

TEST(PointMaze, DenseRewardIsMinusDistance) {
  PointMazeEnv env = u_env(300, false);
  env.reset(1, ResetMode::kEval);
  StepResult r = env.step({0.5, 0.5});
  EXPECT_DOUBLE_EQ(r.reward, -r.info.distance);
  EXPECT_FALSE(env.spec().sparse_reward);
}

TEST(PointMaze, VectorizedRewardMatchesGoalReward) {
  for (bool sparse : {true, false}) {
    PointMazeEnv env = u_env(300, sparse);
    Rng rng(3);
    const int n = 64;
    std::vector<double> ach(2 * n), des(2 * n), out(n);
    for (int i = 0; i < 2 * n; ++i) {
      ach[static_cast<size_t>(i)] = rng.uniform(-1, 1);
      des[static_cast<size_t>(i)] = rng.uniform(-1, 1);
    }
    // exactly at the threshold counts as success
    ach[0] = 0;
    ach[1] = 0;
    des[0] = 0.5;
    des[1] = 0;
    env.compute_reward(ach.data(), des.data(), n, out.data());
    for (int i = 0; i < n; ++i)
      EXPECT_EQ(out[static_cast<size_t>(i)],
                goal_reward(env.spec(), &ach[static_cast<size_t>(2 * i)],
                            &des[static_cast<size_t>(2 * i)]));
    EXPECT_EQ(out[0], sparse ? 0.0 : -0.5);
  }
}

TEST(PointMaze, TruncatesAtMaxEpisodeSteps) {
  auto env = make_env("pointmaze-u");
  env->reset(1, ResetMode::kEval);
  for (int t = 1; t <= 300; ++t) {
    StepResult r = env->step({0.0, 0.0});
    ASSERT_EQ(r.truncated, t == 300) << "step " << t;
    ASSERT_FALSE(r.terminated);
  }
  // a new episode starts counting again
  env->reset(ResetMode::kTrain);
  EXPECT_FALSE(env->step({0.0, 0.0}).truncated);
}

TEST(PointMaze, EvalResetGivesEvalGoal) {
  auto env = make_env("pointmaze-u");
  for (int e = 0; e < 20; ++e) {
    GoalObs o = e == 0 ? env->reset(11, ResetMode::kEval) : env->reset(ResetMode::kEval);
    EXPECT_EQ(o.desired_goal, (Vec{0.0, 8.0}));
    EXPECT_LE(std::abs(o.observation[0]), 0.1);
    EXPECT_LE(std::abs(o.observation[1]), 0.1);
    EXPECT_EQ(o.observation[2], 0.0);
    EXPECT_EQ(o.observation[3], 0.0);
  }
}

TEST(PointMaze, LargeEvalCyclesOgbenchTasks) {
  auto env = make_env("pointmaze-large");
  const MazeSpec& m = *env->maze();
  const int cells[5][4] = {{1, 1, 7, 10}, {5, 4, 7, 1}, {7, 4, 1, 10}, {3, 8, 5, 4}, {1, 1, 5, 4}};
  for (int e = 0; e < 12; ++e) {
    GoalObs o = e == 0 ? env->reset(5, ResetMode::kEval) : env->reset(ResetMode::kEval);
    const int* c = cells[e % 5];
    auto s = m.cell_center(c[0], c[1]);
    auto g = m.cell_center(c[2], c[3]);
    EXPECT_EQ(o.desired_goal, (Vec{g[0], g[1]})) << "episode " << e;
    EXPECT_NEAR(o.observation[0], s[0], 0.1);
    EXPECT_NEAR(o.observation[1], s[1], 0.1);
  }
  // OGBench's coordinates: task 1 is (0, 0) -> (36, 24)
  GoalObs o = env->reset(5, ResetMode::kEval);  // a seeded reset restarts the cycle
  EXPECT_EQ(o.desired_goal, (Vec{36.0, 24.0}));
  EXPECT_EQ(env->spec().success_threshold, 1.0);
  EXPECT_EQ(env->spec().max_episode_steps, 1000);
}

TEST(PointMaze, TrainingStartsAndGoalsAreFree) {
  for (const char* name : {"pointmaze-u", "pointmaze-large"}) {
    auto env = make_env(name);
    const MazeSpec& m = *env->maze();
    std::set<std::array<int, 2>> goal_cells;
    env->reset(9, ResetMode::kTrain);
    for (int e = 0; e < 2000; ++e) {
      GoalObs o = env->reset(ResetMode::kTrain);
      const double r = PointMazeEnv::kRadius + PointMazeEnv::kSampleMargin;
      ASSERT_TRUE(m.point_free(o.desired_goal[0], o.desired_goal[1], r));
      ASSERT_TRUE(m.point_free(o.observation[0], o.observation[1], r));
      ASSERT_EQ(o.achieved_goal[0], o.observation[0]);
      goal_cells.insert(m.cell_of(o.desired_goal[0], o.desired_goal[1]));
    }
    EXPECT_EQ(goal_cells.size(), m.free_cells().size()) << name;  // every free cell is used
  }
}

// The Theorem 1 protocols: corridor and holdout share five eval goals in the G cell, reached
// from the far end of its row; holdout draws no training goal there, corridor does.
TEST(PointMaze, HoldoutKeepsTrainingGoalsOutOfTheGCell) {
  EXPECT_EQ(env_protocols("pointmaze-u"),
            (std::vector<std::string>{"hrac", "corridor", "holdout"}));
  auto in_g_cell = [](const Vec& g) { return std::abs(g[0]) <= 2 && std::abs(g[1] - 8) <= 2; };
  for (const char* protocol : {"corridor", "holdout"}) {
    EnvOptions o;
    o.protocol = protocol;
    auto env = make_env("pointmaze-u", o);
    const bool holdout = std::string(protocol) == "holdout";
    ASSERT_EQ(env->spec().held_out_goals.size(), holdout ? 1u : 0u);
    std::set<std::pair<double, double>> goals;
    for (int e = 0; e < 10; ++e) {
      GoalObs g = e == 0 ? env->reset(3, ResetMode::kEval) : env->reset(ResetMode::kEval);
      EXPECT_TRUE(in_g_cell(g.desired_goal)) << protocol;
      EXPECT_TRUE(!holdout || is_held_out(env->spec(), g.desired_goal.data()));
      EXPECT_NEAR(g.observation[0], 8, 0.1);
      EXPECT_NEAR(g.observation[1], 8, 0.1);
      goals.insert({g.desired_goal[0], g.desired_goal[1]});
    }
    EXPECT_EQ(goals.size(), 5u);
    EXPECT_TRUE(goals.count({0.0, 8.0}) && goals.count({-1.0, 9.0}));
    int in_cell = 0;
    env->reset(4, ResetMode::kTrain);
    for (int e = 0; e < 3000; ++e) {
      GoalObs g = env->reset(ResetMode::kTrain);
      in_cell += in_g_cell(g.desired_goal);
      if (holdout) {
        ASSERT_FALSE(is_held_out(env->spec(), g.desired_goal.data()));
      }
      // starts are not held out: the agent may start (and pass) there
    }
    if (holdout) {
      EXPECT_EQ(in_cell, 0);
      EXPECT_NE(env->spec().protocol.find("outside [-2, 2] x [6, 10]"), std::string::npos)
          << env->spec().protocol;
    } else {
      EXPECT_NEAR(in_cell / 3000.0, 1.0 / 7, 0.03);  // one of the seven free cells
    }
  }
  // the default is HRAC's, with or without its name
  EnvOptions hrac;
  hrac.protocol = "hrac";
  EXPECT_EQ(make_env("pointmaze-u", hrac)->spec().protocol,
            make_env("pointmaze-u")->spec().protocol);
  EXPECT_TRUE(make_env("pointmaze-u")->spec().held_out_goals.empty());
}

TEST(PointMaze, HeldOutBoxesAreChecked) {
  MazeSpec m = load_maze(maze_path("pointmaze-u"));
  PointMazeProtocol p;
  p.name = "box";
  p.eval_tasks = {{{{0, 0}}, {{0, 8}}}};
  p.held_out_goals = {GoalBox{{1, 1}, {0, 2}}};
  EXPECT_EQ(error_of([&] { PointMazeEnv env(m, p); }),
            "box: held-out goal box 0 must be two (x, y) corners with low <= high");
  p.held_out_goals = {GoalBox{{-10, -10}, {20, 20}}};  // the whole maze
  PointMazeEnv env(m, p);
  EXPECT_NE(error_of([&] { env.reset(1, ResetMode::kTrain); }).find("cover all free space"),
            std::string::npos);
}

TEST(PointMaze, EvalStartTrainMode) {
  PointMazeProtocol p;
  p.name = "fixed-start";
  p.eval_tasks = {{{{0, 0}}, {{0, 8}}}};
  p.train_start = TrainStart::kEvalStart;
  PointMazeEnv env(load_maze(maze_path("pointmaze-u")), p);
  env.reset(1, ResetMode::kTrain);
  for (int e = 0; e < 50; ++e) {
    GoalObs o = env.reset(ResetMode::kTrain);
    EXPECT_LE(std::abs(o.observation[0]), 0.1);
    EXPECT_LE(std::abs(o.observation[1]), 0.1);
  }
}

TEST(PointMaze, InvalidProtocolIsAnError) {
  MazeSpec m = load_maze(maze_path("pointmaze-u"));
  PointMazeProtocol p;
  p.name = "bad";
  EXPECT_NE(error_of([&] { PointMazeEnv env(m, p); }).find("bad: protocol has no eval task"),
            std::string::npos);
  p.eval_tasks = {{{{0, 0}}, {{0, 4}}}};  // goal inside the wall row
  EXPECT_NE(
      error_of([&] { PointMazeEnv env(m, p); }).find("eval task 0 goal (0, 4) overlaps a wall"),
      std::string::npos);
}

TEST(PointMaze, MovedEnvKeepsWorking) {
  PointMazeEnv a = u_env();
  a.reset(4, ResetMode::kTrain);
  a.step({1.0, 0.0});
  PointMazeEnv b = std::move(a);
  StepResult r = b.step({1.0, 0.0});
  EXPECT_EQ(r.obs.observation.size(), 4u);
  PointMazeEnv c = u_env();
  c = std::move(b);
  c.reset(ResetMode::kEval);
  EXPECT_EQ(c.step({0.0, 0.0}).obs.desired_goal, (Vec{0.0, 8.0}));
}

TEST(Registry, NamesAndUnknown) {
  std::vector<std::string> names = {
      "pointmaze-u",    "pointmaze-large", "antmaze",       "antmaze-sparse",  "antpush",
      "antfall",        "ant-u",           "ant-s",         "ant-pi",          "ant-omega",
      "antmaze-medium", "antmaze-large",   "antmaze-giant", "antmaze-complex", "antgather"};
  // the grid tasks (envs/grid_tasks.h) follow
  for (const char* g : {"keychest", "minigrid-keycorridor-s4r3", "visual-spiral", "visual-loop",
                        "visual-4goal", "visual-8goal"})
    names.push_back(g);
  names.push_back("sawyer-push");  // envs/sawyer_push.h
  EXPECT_EQ(env_names(), names);
  std::string valid;
  for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + n;
  EXPECT_EQ(error_of([] { make_env("ant-maze"); }),
            "unknown env 'ant-maze' (valid: " + valid + ")");
  for (const auto& n : env_names()) {
    auto env = make_env(n);
    EXPECT_EQ(env->spec().name, n);
    // the grid tasks (envs/grid_tasks.h) have their layouts built in and no physics model
    const bool grid = env->spec().num_actions > 0;
    // sawyer-push: a MuJoCo table top without a maze
    EXPECT_EQ(env->maze() != nullptr, !grid && n != "sawyer-push") << n;
    EXPECT_EQ(env->mjcf().empty(), grid) << n;
    EXPECT_EQ(env->spec().protocol.rfind(n + ":", 0), 0u) << env->spec().protocol;
  }
}

TEST(Registry, MazeDirAndOverride) {
  EXPECT_EQ(maze_dir(), std::string(DGRL_SOURCE_DIR) + "/configs/mazes");
  ::setenv("DGRL_MAZE_DIR", "/somewhere/else", 1);
  EXPECT_EQ(maze_dir(), "/somewhere/else");
  EXPECT_NE(error_of([] { make_env("pointmaze-u"); }).find("/somewhere/else/pointmaze-u.yaml"),
            std::string::npos);
  ::unsetenv("DGRL_MAZE_DIR");
  EnvOptions o;
  o.maze_file = "/no/such/maze.yaml";
  EXPECT_NE(error_of([&] { make_env("pointmaze-u", o); }).find("/no/such/maze.yaml"),
            std::string::npos);
  o.maze_file = maze_path("pointmaze-large");
  auto env = make_env("pointmaze-u", o);  // eval task from the file's S and first G
  EXPECT_EQ(env->maze()->name, "pointmaze-large");
  EXPECT_EQ(env->reset(1, ResetMode::kEval).desired_goal.size(), 2u);
}

}  // namespace
}  // namespace dgrl
