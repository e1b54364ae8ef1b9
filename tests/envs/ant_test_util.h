#pragma once
// Helpers shared by the Ant task tests (ant_maze_test.cpp, ant_protocol_test.cpp).
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "core/rng.h"
#include "envs/ant_maze.h"
#include "envs/registry.h"

namespace dgrl {

inline std::unique_ptr<AntMazeEnv> ant(const std::string& task, const std::string& protocol = "") {
  EnvOptions o;
  o.protocol = protocol;
  std::unique_ptr<GoalEnv> e = make_env(task, o);
  auto* a = dynamic_cast<AntMazeEnv*>(e.get());
  EXPECT_NE(a, nullptr) << task;
  e.release();
  return std::unique_ptr<AntMazeEnv>(a);
}

inline Vec random_action(Rng& r) {
  Vec a(8);
  for (auto& v : a) v = r.uniform(-1, 1);
  return a;
}

inline bool all_finite(const Vec& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// Puts the torso at (x, y[, z]) with the current joint angles and zero velocity.
inline void teleport(AntMazeEnv& env, double x, double y, double z = NAN) {
  mjData* d = env.data();
  d->qpos[0] = x;
  d->qpos[1] = y;
  if (!std::isnan(z)) d->qpos[2] = z;
  for (int i = 0; i < env.model()->nv; ++i) d->qvel[i] = 0;
  mj_forward(env.model(), d);
}

// A constant external force on the torso (world frame), kept until changed.
inline void push_torso(AntMazeEnv& env, double fx, double fy) {
  int torso = mj_name2id(env.model(), mjOBJ_BODY, "torso");
  ASSERT_GE(torso, 0);
  env.data()->xfrc_applied[6 * torso + 0] = fx;
  env.data()->xfrc_applied[6 * torso + 1] = fy;
}

}  // namespace dgrl
