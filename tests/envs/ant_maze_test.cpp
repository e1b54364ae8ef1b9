// The Ant tasks' model and physics: the HIRO ant, its walls, blocks and chasms.
#include "envs/ant_maze.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "ant_test_util.h"
#include "core/rng.h"
#include "envs/ant_tasks.h"
#include "envs/registry.h"

namespace dgrl {
namespace {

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

}  // namespace
}  // namespace dgrl
