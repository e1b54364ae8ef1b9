#pragma once
// AntGatherEnv: HIRO's and HRAC's AntGather, the HIRO ant collecting apples (+1) and avoiding
// bombs (-1) in a walled square, as HRAC's code has it (trzhang0116/HRAC envs/gather_env.py,
// "modified from rllab gather_env.py", with envs/ant.py as the robot and the GatherEnv wrapper of
// envs/__init__.py). The robot is dgrl's HIRO ant (envs/ant_maze.h), held inside so that its
// physics, reset noise and checks are the ones every Ant task uses.
//
// Facts, with their sources (HRAC = trzhang0116/HRAC, rllab = rll/rllab
// rllab/envs/mujoco/gather/gather_env.py):
//   objects: n_apples 8, n_bombs 8 (HRAC envs/gather_env.py; the same as rllab's defaults).
//   activity_range 10 (HRAC; rllab's default is 6): each object's x and y are drawn as
//     randint(-range / 2, range / 2) * 2 with numpy's exclusive upper bound, so objects lie on
//     the even integers {-10, -8, ..., 8} on both axes, never at +10 (kept, asymmetry included).
//     Apples are drawn first, then bombs; a draw is redone when x^2 + y^2 < spacing^2 or the
//     cell is taken, so all 16 cells differ and, with robot_object_spacing 2 (HRAC = rllab),
//     only the origin is excluded (cells at distance exactly 2 are allowed).
//   walls: four boxes at +-(activity_range + 1) = +-11, half-thickness 0.5, half-length 11.5,
//     1 m above the floor (HRAC = rllab: pos "0 -%d 0", size "%d.5 0.5 1"). Here they are the
//     border of a 23 x 23 grid of 1 m cells centred on the origin: the same boxes, and the
//     arena is a MazeSpec that planners, maps and renders read like any maze.
//   catch: an object is taken when (ox - x)^2 + (oy - y)^2 < catch_range^2, catch_range 1
//     (HRAC = rllab), (x, y) the torso; every object caught in a step counts; taken objects are
//     removed and never respawn; the episode terminates when none is left (HRAC's base env
//     returns done = no objects; the GatherEnv wrapper passes it on).
//   reward: +1 per apple, -1 per bomb caught in the step; coef_inner_rew 0, so nothing else
//     (HRAC). dying_cost -10 never applies: HRAC's AntEnv.step always returns done = False.
//   episode: 500 steps (HRAC envs/__init__.py GatherEnv.step: done or count >= 500); the same
//     layout distribution in training and evaluation (HRAC evaluates on the training env).
//   seeding: HRAC draws the layout from np.random.RandomState(seed), created once and never
//     reseeded, so each episode continues the stream; the ant's reset noise has a second
//     RandomState(seed). Here the same two streams: the ant's (AntMazeEnv, seeded with `seed`)
//     and the layout's (seeded with derive_seed(seed, "antgather-objects"), so that the two do
//     not repeat each other's numbers as HRAC's two equal seeds do); reset(seed) reseeds both,
//     reset(mode) continues both. The numbers are not numpy's; the distribution is HRAC's.
//   start: the torso at U(-0.1, 0.1)^2 (HRAC's reset_model noise on every qpos, x and y
//     included) with the ant's usual joint noise.
//   sensors (rllab get_readings, HRAC's copy): n_bins 10 apple and 10 bomb readings,
//     sensor_range 6, sensor_span 2 pi (HRAC; rllab's default span is pi). Objects are visited
//     farthest first, so a nearer object of the same kind overwrites a farther one in its bin;
//     one beyond sensor_range is skipped; its angle atan2(oy - y, ox - x) - ori, wrapped to
//     (-pi, pi] as Python's % does, gives bin int((angle + span / 2) / (span / n_bins)) and
//     reading 1 - dist / sensor_range. ori is the torso heading: the yaw of the torso's x axis
//     projected on the floor (HRAC AntEnv.get_ori). Straight ahead (angle 0) is the lower edge
//     of bin n_bins / 2 with the 2 pi span.
//
// Choices where the sources give no number or dgrl needs one:
//   - An angle of exactly +span / 2 would index bin n_bins (rllab and HRAC raise IndexError);
//     it goes to the last bin here.
//   - The torso position for catching and sensing is qpos[0:2], the state after the step;
//     HRAC reads get_body_com("torso") (data.xpos), which MuJoCo last computed inside the step,
//     up to one 0.02 s substep earlier (a few cm).
//   - Observation scale for normalisation (EnvSpec::obs_scale): readings and time map to [-1, 1].
//
// Goal interface. AntGather has no goal position: HRAC's wrapper returns desired_goal None and
// its manager takes no goal input (goal_dim 0), proposing (x, y) subgoals from the observation
// alone, rewarded with the summed env reward (man_rew_scale 1 for AntGather, HRAC main.py).
// dgrl's GoalEnv always has a goal, so:
//   goal_dim 2, achieved_goal = torso (x, y) (observation[0:2], achieved_in_obs 0: the subgoal
//   space of HRAC's controller), desired_goal = (0, 0) and unused (a constant input adds nothing
//   to the manager), reward = apples - bombs caught, info.is_success never, info.distance 0,
//   terminated when every object is taken, dense reward, success_threshold 0.
// compute_reward() gives 0: the task reward depends on the objects, which a goal pair does not
// hold, so HER relabelling has nothing to relabel here; learn from the step rewards.
//
// Observation (50-d, HRAC's get_current_obs):
//   [0..28]  the ant: qpos[0:15], qvel[0:14] (see envs/ant_maze.h)
//   [29..38] apple readings, bin 0 at angle -span/2 (behind, for the 2 pi span)
//   [39..48] bomb readings
//   [49]     0.01 * (steps taken in the episode)   (HRAC: self.t * 0.01; the mazes use 0.001)
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/rng.h"
#include "envs/ant_maze.h"
#include "envs/mujoco_env.h"

namespace dgrl {

// HRAC's GatherEnv arguments (their defaults) and HRAC's episode length.
struct AntGatherSettings {
  int n_apples = 8;
  int n_bombs = 8;
  int activity_range = 10;  // objects on the even integers of [-range, range); walls at range + 1
  double robot_object_spacing = 2.0;
  double catch_range = 1.0;
  int n_bins = 10;
  double sensor_range = 6.0;
  double sensor_span = 2 * M_PI;
  int max_episode_steps = 500;
};

struct AntGatherObject {
  double x = 0, y = 0;
  bool apple = true;  // false: a bomb
};

class AntGatherEnv : public GoalEnv, public MujocoEnv {
 public:
  static constexpr double kTimeScale = 0.01;  // observation[obs_dim - 1] = kTimeScale * step
  static constexpr double kStartNoise = 0.1;  // torso x, y at reset: U(-0.1, 0.1) each

  // Throws dgrl::Error naming the setting if one is out of range (e.g. more objects than cells).
  explicit AntGatherEnv(AntGatherSettings settings = {});

  const EnvSpec& spec() const override { return spec_; }
  // Reseeds the ant's and the layout's streams, then draws a new layout and start.
  GoalObs reset(uint64_t seed, ResetMode mode) override;
  // Continues both streams (as HRAC's never-reseeded RandomState): a new layout each episode.
  GoalObs reset(ResetMode mode) override;
  // The ant's step (clipping and checks of AntMazeEnv::step), then catching and sensing.
  StepResult step(const Vec& action) override;
  // 0 for every pair: see the header comment.
  void compute_reward(const double* achieved, const double* desired, int n,
                      double* out) const override;
  const MazeSpec* maze() const override { return ant_.maze(); }
  std::string mjcf() const override { return ant_.mjcf(); }
  // "<ant stream>#<layout stream>"
  std::string rng_state() const override;
  void set_rng_state(const std::string& s) override;

  // MujocoEnv. There is no goal to draw, so desired_goal() is empty.
  const mjModel_* model() const override { return ant_.model(); }
  mjData_* data() override { return ant_.data(); }
  const mjData_* data() const override { return ant_.data(); }
  std::string agent_body() const override { return ant_.agent_body(); }
  Vec desired_goal() const override { return {}; }
  double dt() const override { return ant_.dt(); }

  const AntGatherSettings& settings() const { return settings_; }
  // The objects not taken yet, apples first in their drawing order, then bombs.
  const std::vector<AntGatherObject>& objects() const { return objects_; }
  // Replaces the objects between steps (tests, tools); observe() shows the new readings.
  void set_objects(std::vector<AntGatherObject> objects) { objects_ = std::move(objects); }
  int episode_steps() const { return steps_; }
  // Observation of the current state (after a reset); reads the pose from qpos, so a pose set
  // between steps shows without mj_forward.
  GoalObs observe() const;

  // rllab's get_readings for a torso at (x, y) heading `ori` (rad): n_bins apple readings into
  // apple[], n_bins bomb readings into bomb[].
  static void readings(const AntGatherSettings& s, const std::vector<AntGatherObject>& objects,
                       double x, double y, double ori, double* apple, double* bomb);
  // HRAC's AntEnv.get_ori: heading of the torso's x axis in the floor plane for the torso
  // quaternion (w, x, y, z) = qpos[3:7].
  static double heading(const double* quat);

 private:
  void draw_objects();
  GoalObs start_episode(uint64_t seed, bool reseed, ResetMode mode);

  AntGatherSettings settings_;
  AntMazeEnv ant_;
  EnvSpec spec_;
  Rng objects_rng_;
  std::vector<AntGatherObject> objects_;
  int steps_ = 0;
  bool started_ = false;
};

}  // namespace dgrl
