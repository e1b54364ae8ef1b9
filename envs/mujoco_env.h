#pragma once
// MujocoEnv: what a renderer (envs/renderer.h) needs from a MuJoCo-based goal env. PointMazeEnv and
// AntMazeEnv implement it next to GoalEnv, so code holding a GoalEnv finds it with
//   if (auto* mj = dynamic_cast<MujocoEnv*>(&env)) ...
// No MuJoCo header is included: the types are MuJoCo's own struct tags, complete only in files
// that include <mujoco/mujoco.h>.
#include <string>

#include "core/goal_env.h"

struct mjModel_;
struct mjData_;

namespace dgrl {

class MujocoEnv {
 public:
  virtual ~MujocoEnv() = default;
  // The simulated model and its state. Changing the state between steps (e.g. setting qpos to
  // pose the robot) is allowed; call mj_forward afterwards so that positions follow.
  virtual const mjModel_* model() const = 0;
  virtual mjData_* data() = 0;
  virtual const mjData_* data() const = 0;
  // Name of the robot's root body: the tracking camera follows it, and 2-D goal markers are drawn
  // at its current height.
  virtual std::string agent_body() const = 0;
  // The current episode's desired goal (goal_dim values, world units; empty before a reset).
  virtual Vec desired_goal() const = 0;
  // Seconds of simulated time per env step (a video at 1/dt() frames/s plays in real time).
  virtual double dt() const = 0;
};

}  // namespace dgrl
