#include "envs/ant_maze.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/error.h"
#include "core/rng.h"
#include "envs/ant_tasks.h"
#include "envs/registry.h"
#include "test_util.h"

namespace dgrl {
namespace {

std::unique_ptr<AntMazeEnv> ant(const std::string& task, const std::string& protocol = "") {
  EnvOptions o;
  o.protocol = protocol;
  std::unique_ptr<GoalEnv> e = make_env(task, o);
  auto* a = dynamic_cast<AntMazeEnv*>(e.get());
  EXPECT_NE(a, nullptr) << task;
  e.release();
  return std::unique_ptr<AntMazeEnv>(a);
}

Vec random_action(Rng& r) {
  Vec a(8);
  for (auto& v : a) v = r.uniform(-1, 1);
  return a;
}

bool all_finite(const Vec& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Puts the torso at (x, y[, z]) with the current joint angles and zero velocity.
void teleport(AntMazeEnv& env, double x, double y, double z = NAN) {
  mjData* d = env.data();
  d->qpos[0] = x;
  d->qpos[1] = y;
  if (!std::isnan(z)) d->qpos[2] = z;
  for (int i = 0; i < env.model()->nv; ++i) d->qvel[i] = 0;
  mj_forward(env.model(), d);
}

// A constant external force on the torso (world frame), kept until changed.
void push_torso(AntMazeEnv& env, double fx, double fy) {
  int torso = mj_name2id(env.model(), mjOBJ_BODY, "torso");
  ASSERT_GE(torso, 0);
  env.data()->xfrc_applied[6 * torso + 0] = fx;
  env.data()->xfrc_applied[6 * torso + 1] = fy;
}

TEST(AntMaze, ModelIsTheHiroAnt) {
  auto env = ant("antmaze");
  const mjModel* m = env->model();
  EXPECT_EQ(m->nq, 15);
  EXPECT_EQ(m->nv, 14);
  EXPECT_EQ(m->nu, 8);
  EXPECT_DOUBLE_EQ(m->opt.timestep, 0.02);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  EXPECT_DOUBLE_EQ(env->dt(), 0.1);
  const char* order[8] = {"hip_4", "ankle_4", "hip_1", "ankle_1",
                          "hip_2", "ankle_2", "hip_3", "ankle_3"};
  for (int u = 0; u < 8; ++u) {
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * u], 30.0);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * u], -1.0);
    EXPECT_DOUBLE_EQ(m->actuator_ctrlrange[2 * u + 1], 1.0);
    int j = m->actuator_trnid[2 * u];
    EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, j), order[u]);
  }
  // qpos layout: root (7), then hip_1, ankle_1, ..., hip_4, ankle_4
  const char* joints[8] = {"hip_1", "ankle_1", "hip_2", "ankle_2",
                           "hip_3", "ankle_3", "hip_4", "ankle_4"};
  for (int k = 0; k < 8; ++k)
    EXPECT_EQ(m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, joints[k])], 7 + k) << joints[k];
  // the floor, the wall boxes, the torso and 12 leg capsules
  int boxes = 0;
  for (int g = 0; g < m->ngeom; ++g) boxes += m->geom_type[g] == mjGEOM_BOX;
  EXPECT_EQ(m->ngeom, boxes + 1 + 1 + 12);
  EXPECT_NE(env->mjcf().find("integrator=\"RK4\""), std::string::npos);
}

// Wall boxes are wall cells merged into rectangles of at most 12 m: fewer geoms in the big mazes,
// the same covered area (cells are disjoint; extra walls are kept as they are), standing on the
// floor or the platform.
TEST(AntMaze, MergedWallsCoverTheWallCells) {
  for (const char* name : {"antmaze", "antmaze-giant", "ant-pi", "antfall"}) {
    auto env = ant(name);
    const mjModel* m = env->model();
    const MazeSpec& maze = *env->maze();
    double want = 0, got = 0;
    for (const Rect& r : maze.wall_rects()) want += (r.x_max - r.x_min) * (r.y_max - r.y_min);
    int walls = 0;
    for (int g = 0; g < m->ngeom; ++g) {
      std::string n = mj_id2name(m, mjOBJ_GEOM, g) ? mj_id2name(m, mjOBJ_GEOM, g) : "";
      if (n.rfind("wall", 0) != 0) continue;
      ++walls;
      got += 4 * m->geom_size[3 * g] * m->geom_size[3 * g + 1];
      EXPECT_DOUBLE_EQ(2 * m->geom_size[3 * g + 2], maze.wall_height) << name;
      EXPECT_DOUBLE_EQ(m->geom_pos[3 * g + 2] - m->geom_size[3 * g + 2],
                       env->extras().platform_height)
          << name;
    }
    EXPECT_NEAR(got, want, 1e-9 * want) << name;
    EXPECT_LE(walls, static_cast<int>(maze.wall_rects().size())) << name;
    if (maze.cell_size <= 4) {
      EXPECT_LT(walls, static_cast<int>(maze.wall_rects().size())) << name;
    }
    // every free cell centre is clear of every wall box
    for (const auto& c : maze.free_cells()) {
      auto p = maze.cell_center(c[0], c[1]);
      for (int g = 0; g < m->ngeom; ++g) {
        std::string n = mj_id2name(m, mjOBJ_GEOM, g) ? mj_id2name(m, mjOBJ_GEOM, g) : "";
        if (n.rfind("wall", 0) != 0 || !maze.extra_walls.empty()) continue;
        const bool inside = std::abs(p[0] - m->geom_pos[3 * g]) < m->geom_size[3 * g] &&
                            std::abs(p[1] - m->geom_pos[3 * g + 1]) < m->geom_size[3 * g + 1];
        EXPECT_FALSE(inside) << name << " cell (" << c[0] << ", " << c[1] << ") in " << n;
      }
    }
  }
}

TEST(AntMaze, ObservationLayoutIsHrac) {
  auto env = ant("antmaze");
  GoalObs o = env->reset(3, ResetMode::kEval);
  ASSERT_EQ(o.observation.size(), 30u);
  Rng r(1);
  StepResult s;
  for (int t = 0; t < 7; ++t) s = env->step(random_action(r));
  const mjData* d = env->data();
  for (int i = 0; i < 15; ++i) EXPECT_EQ(s.obs.observation[static_cast<size_t>(i)], d->qpos[i]);
  for (int i = 0; i < 14; ++i)
    EXPECT_EQ(s.obs.observation[static_cast<size_t>(15 + i)], d->qvel[i]);
  EXPECT_DOUBLE_EQ(s.obs.observation[29], 0.007);
  EXPECT_EQ(s.obs.achieved_goal, (Vec{d->qpos[0], d->qpos[1]}));
  EXPECT_EQ(env->spec().obs_dim, 30);
  EXPECT_EQ(env->spec().act_dim, 8);
  EXPECT_EQ(env->spec().obs_scale.size(), 30u);
  EXPECT_EQ(env->spec().obs_offset.size(), 30u);
}

TEST(AntMaze, EveryTaskLoadsAndSteps) {
  for (const auto& name : ant_task_names()) {
    for (const auto& proto : ant_protocols(name)) {
      auto env = ant(name, proto);
      const EnvSpec& s = env->spec();
      EXPECT_EQ(s.name, name);
      EXPECT_EQ(s.protocol.rfind(name + ": protocol '" + proto + "'", 0), 0u) << s.protocol;
      EXPECT_EQ(s.protocol.find('\n'), std::string::npos);
      EXPECT_EQ(s.goal_dim, name == "antfall" ? 3 : 2);
      Rng r(5);
      for (ResetMode mode : {ResetMode::kTrain, ResetMode::kEval}) {
        GoalObs o = env->reset(11, mode);
        ASSERT_TRUE(all_finite(o.observation)) << name;
        ASSERT_EQ(o.desired_goal.size(), static_cast<size_t>(s.goal_dim));
        for (int t = 0; t < 20; ++t) {
          StepResult st = env->step(random_action(r));
          ASSERT_TRUE(all_finite(st.obs.observation)) << name << " step " << t;
        }
      }
    }
  }
}

TEST(AntMaze, RandomActionsStayFiniteAndWalk) {
  auto env = ant("antmaze");
  Rng r(2);
  GoalObs o = env->reset(2, ResetMode::kEval);
  double max_move = 0;
  int episodes = 0;
  for (int t = 0; t < 2000; ++t) {
    StepResult s = env->step(random_action(r));
    ASSERT_TRUE(all_finite(s.obs.observation)) << "step " << t;
    const double z = s.obs.observation[2];
    ASSERT_GT(z, 0.0) << "step " << t;  // never through the floor
    ASSERT_LT(z, 2.0) << "step " << t;  // never launched
    max_move = std::max(max_move, std::hypot(s.obs.observation[0] - o.observation[0],
                                             s.obs.observation[1] - o.observation[1]));
    if (s.truncated) {
      o = env->reset(ResetMode::kEval);
      ++episodes;
    }
  }
  EXPECT_EQ(episodes, 4);
  EXPECT_GT(max_move, 0.3) << "random actions should move the ant";
}

// Drives the torso from `from` towards a wall face with a start speed and a constant force along
// axis `ax` (sign `dir`) and returns the farthest the torso centre got along that axis.
double drive_into_wall(AntMazeEnv& env, double x, double y, int ax, double dir, double force) {
  env.reset(1, ResetMode::kEval);
  teleport(env, x, y);
  env.data()->qvel[ax] = 5.0 * dir;
  push_torso(env, ax == 0 ? dir * force : 0, ax == 1 ? dir * force : 0);
  double far = -1e9;
  for (int t = 0; t < 100; ++t) {
    StepResult s = env.step(Vec(8, 0.0));
    far = std::max(far, dir * s.obs.observation[static_cast<size_t>(ax)]);
  }
  return dir * far;
}

TEST(AntMaze, WallsStopTheAnt) {
  auto env = ant("antmaze");
  // U-maze, start cell (1, 1) spans x in [-4, 4], y in [-4, 4]; left wall face x = -4, top face
  // (wall cell (2, 1)) y = 4. At 5 m/s plus 50 N (5x the ant's weight) the torso sphere (r 0.25)
  // sinks at most a few centimetres into HIRO's soft contacts; at 200 N it still stays out.
  EXPECT_GT(drive_into_wall(*env, -2.0, 0.0, 0, -1, 50), -4.0 + 0.25 - 0.1);
  EXPECT_LT(drive_into_wall(*env, 0.0, 2.0, 1, +1, 50), 4.0 - 0.25 + 0.1);
  EXPECT_GT(drive_into_wall(*env, -2.0, 0.0, 0, -1, 200), -4.0 + 0.1);
  EXPECT_LT(drive_into_wall(*env, 0.0, 2.0, 1, +1, 200), 4.0 - 0.1);
}

TEST(AntMaze, ThinExtraWallsStopTheAnt) {
  // ant-u's central wall is an extra wall, x in [-0.75, 0.75] for y in [-6, 9].
  auto env = ant("ant-u");
  EXPECT_LT(drive_into_wall(*env, -2.0, 3.0, 0, +1, 50), -0.75 - 0.25 + 0.1);
  EXPECT_GT(drive_into_wall(*env, 2.0, 3.0, 0, -1, 200), 0.75 + 0.1);
}

TEST(AntMaze, PushedBlockMoves) {
  auto env = ant("antpush");
  env->reset(1, ResetMode::kEval);
  ASSERT_EQ(env->model()->nq, 17);  // the block's x and y slides come after the ant
  const int bx = env->block_qpos(0, 0), by = env->block_qpos(0, 1);
  ASSERT_EQ(bx, 15);
  ASSERT_EQ(by, 16);
  EXPECT_EQ(env->block_qpos(0, 2), -1);
  // The block fills cell (2, 2): x in [-4, 4], y in [4, 12]. Put the ant left of it in cell (2, 1)
  // and push the torso right.
  teleport(*env, -5.5, 8.0);
  push_torso(*env, 20, 0);
  for (int t = 0; t < 10; ++t) env->step(Vec(8, 0.0));
  EXPECT_GT(env->data()->qpos[bx], 0.5) << "the block should move when pushed";
  EXPECT_TRUE(all_finite(env->observe().observation));
  // pushed on, it stops at the wall cell (2, 4), whose face is x = 12 (block half-width 3.96)
  for (int t = 0; t < 60; ++t) env->step(Vec(8, 0.0));
  EXPECT_LT(env->data()->qpos[bx], 12.0 - 3.96 + 0.05);
  EXPECT_GT(env->data()->qpos[bx], 7.0);
  // without a push the block stays put
  env->reset(2, ResetMode::kEval);
  for (int t = 0; t < 40; ++t) env->step(Vec(8, 0.0));
  EXPECT_NEAR(env->data()->qpos[bx], 0.0, 1e-6);
}

TEST(AntMaze, AntFallsIntoTheChasm) {
  auto env = ant("antfall");
  GoalObs o = env->reset(1, ResetMode::kEval);
  EXPECT_GT(o.observation[2], 4.5);  // standing on the 4 m platform
  // On the platform the ant stays up.
  for (int t = 0; t < 20; ++t) env->step(Vec(8, 0.0));
  EXPECT_GT(env->observe().observation[2], 4.0);
  // Over the chasm cell (3, 1), centre (0, 16), there is no floor until z = 0.
  teleport(*env, 0.0, 16.0, 4.75);
  for (int t = 0; t < 20; ++t) env->step(Vec(8, 0.0));
  EXPECT_LT(env->observe().observation[2], 1.5) << "the ant should fall into the chasm";
  EXPECT_EQ(env->observe().achieved_goal.size(), 3u);
}

// What `dgrl graph export` draws besides the walls: AntFall's chasm cells (3, 1) and (3, 2) and its
// block in cell (2, 2), AntPush's block in cell (2, 2), nothing for AntMaze.
TEST(AntMaze, MapFeaturesAreTheChasmsAndTheBlocksAtTheirStart) {
  const MapFeatures fall = ant("antfall")->map_features();
  ASSERT_EQ(fall.chasms.size(), 2u);
  EXPECT_DOUBLE_EQ(fall.chasms[0].x_min, -4.0);
  EXPECT_DOUBLE_EQ(fall.chasms[0].y_min, 12.0);
  EXPECT_DOUBLE_EQ(fall.chasms[0].x_max, 4.0);
  EXPECT_DOUBLE_EQ(fall.chasms[0].y_max, 20.0);
  EXPECT_DOUBLE_EQ(fall.chasms[1].x_min, 4.0);
  ASSERT_EQ(fall.blocks.size(), 1u);
  EXPECT_NEAR(0.5 * (fall.blocks[0].x_min + fall.blocks[0].x_max), 8.0, 1e-12);
  EXPECT_NEAR(0.5 * (fall.blocks[0].y_min + fall.blocks[0].y_max), 8.0, 1e-12);
  EXPECT_NEAR(fall.blocks[0].x_max - fall.blocks[0].x_min, 8.0 * AntMazeEnv::kBlockShrink, 1e-12);

  const MapFeatures push = ant("antpush")->map_features();
  EXPECT_TRUE(push.chasms.empty());
  ASSERT_EQ(push.blocks.size(), 1u);
  EXPECT_NEAR(0.5 * (push.blocks[0].x_min + push.blocks[0].x_max), 0.0, 1e-12);
  EXPECT_NEAR(0.5 * (push.blocks[0].y_min + push.blocks[0].y_max), 8.0, 1e-12);

  const MapFeatures maze = ant("antmaze")->map_features();
  EXPECT_TRUE(maze.chasms.empty());
  EXPECT_TRUE(maze.blocks.empty());
}

TEST(AntMaze, FallBlockPushedIntoTheChasmBecomesABridge) {
  auto env = ant("antfall");
  env->reset(1, ResetMode::kEval);
  const int by = env->block_qpos(0, 1), bz = env->block_qpos(0, 2);
  ASSERT_GE(by, 15);
  ASSERT_GE(bz, 15);
  EXPECT_EQ(env->block_qpos(0, 0), -1);
  for (int t = 0; t < 10; ++t) env->step(Vec(8, 0.0));
  EXPECT_NEAR(env->data()->qpos[bz], 0.0, 0.05);  // held up by the platform
  // The block fills cell (2, 2): x in [4, 12], y in [4, 12]. Push it from cell (1, 2) along +y,
  // one cell over the chasm (its y limit is +8), and let go: it drops to its z limit, level with
  // the platform top, and the ant can stand on it.
  teleport(*env, 8.0, 2.5);
  push_torso(*env, 0, 15);
  for (int t = 0; t < 60 && env->data()->qpos[by] < 7.99; ++t) env->step(Vec(8, 0.0));
  EXPECT_GT(env->data()->qpos[by], 7.99) << "the ant should push the block over the chasm";
  push_torso(*env, 0, 0);
  for (int t = 0; t < 20; ++t) env->step(Vec(8, 0.0));
  EXPECT_NEAR(env->data()->qpos[bz], -4.0, 0.05);
  teleport(*env, 8.0, 16.0, 4.75);
  for (int t = 0; t < 20; ++t) env->step(Vec(8, 0.0));
  EXPECT_GT(env->observe().observation[2], 4.0) << "the ant should stand on the sunk block";
}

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

// Observations and rewards of `episodes` training episodes under seeded random actions.
std::vector<Vec> rollout(GoalEnv& env, uint64_t seed, int episodes, int steps, bool seeded) {
  Rng act(99);
  std::vector<Vec> out;
  for (int e = 0; e < episodes; ++e) {
    GoalObs o =
        (seeded && e == 0) ? env.reset(seed, ResetMode::kTrain) : env.reset(ResetMode::kTrain);
    out.push_back(o.observation);
    out.push_back(o.desired_goal);
    for (int t = 0; t < steps; ++t) {
      StepResult r = env.step(random_action(act));
      out.push_back(r.obs.observation);
      out.push_back({r.reward});
    }
  }
  return out;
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
  EXPECT_TRUE(env_protocols("pointmaze-u").empty());
  EnvOptions o;
  o.protocol = "ris";
  EXPECT_EQ(error_of([&] { make_env("antmaze", o); }),
            "antmaze: unknown protocol 'ris' (valid: hrac, dhrl; empty = hrac)");
  EXPECT_NE(error_of([&] { make_env("pointmaze-u", o); }).find("single protocol"),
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
