#pragma once
// The goal-conditioned environment interface, in the Gymnasium goal-env convention.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/maze_spec.h"

namespace dgrl {

using Vec = std::vector<double>;

// An axis-aligned box of goal space (low and high have goal_dim values, world units).
struct GoalBox {
  Vec low, high;
  bool contains(const double* goal) const;
};

// What every goal env declares about itself. The protocol fields (threshold, time limit, reward)
// are part of the spec so that every result can print the protocol it used.
struct EnvSpec {
  std::string name;              // registry name, e.g. "pointmaze-u"
  int obs_dim = 0;               // length of GoalObs::observation
  int goal_dim = 0;              // length of achieved_goal / desired_goal
  int act_dim = 0;               // length of the action; every component in [-1, 1]
  Vec obs_scale;                 // per-component scale that maps observations to roughly [-1, 1]
  Vec obs_offset;                // normalized = (obs - offset) / scale
  Vec goal_low, goal_high;       // axis-aligned bounds of the goal space (world units)
  int max_episode_steps = 0;     // time limit: truncated=true at this step
  double success_threshold = 0;  // success iff ||achieved - desired||_2 <= threshold
  // > 0: the goal is made of parts of this many components each (visual push: hand x, y and
  // puck x, y), and the distance is the largest part's Euclidean distance, so that success
  // means every part within success_threshold (multiworld's max(hand, puck) test). 0: one part.
  int goal_part_dim = 0;
  bool sparse_reward = true;  // sparse: 0 on success, -1 otherwise; dense: -||achieved - desired||
  std::string protocol;       // one line describing start/goal distributions and the above
  // > 0: discrete actions. act_dim is then 1 and step() reads action[0] as the action's index
  // 0..num_actions-1, an integral value (discrete_action() checks it). 0: continuous actions.
  // The continuous learners (TD3, SAC, RIS) refuse a discrete env.
  int num_actions = 0;
  // observation[k .. k + goal_dim) is the achieved goal (e.g. the ant's torso x, y at k = 0), or
  // -1 when the observation does not hold it; low.relative_goal needs it.
  int achieved_in_obs = -1;
  // The body can end up upside down (the HIRO ant), and StepInfo::flipped says when. Such a body
  // cannot right itself, so the rest of its episode is lost: evaluations and training logs count
  // these episodes, which tells a flipped ant from a wrong route.
  bool can_flip = false;
  // StepResult::reward is the task's own reward (KeyChest's +1 key / +5 chest, MiniGrid's
  // 1 - 0.9 t / T, AntGather's apples - bombs), which compute_reward's goal-reaching reward does
  // not reproduce; false: StepResult::reward equals compute_reward of the step's goals.
  bool task_reward = false;
  // Every observation component is a byte / 255 (pixels in [0, 1]): the replay keeps them as
  // bytes, an eighth of the memory and of the checkpoint of doubles.
  bool obs_bytes = false;
  // > 0: the observation is one frame_px x frame_px RGB frame, row-major HWC with rows top-down
  // (obs_dim = 3 * frame_px^2), which pixel learners read as an image.
  int frame_px = 0;
  // For envs whose goals are given to the agent as observations (the visual mazes): writes the
  // observation (obs_dim values) of the agent at the goal `goal` (goal_dim values, world units)
  // into `out`. Pixel learners (low.algo pixel_dqn) see every goal, relabelled ones included,
  // through it. Empty for the other envs. It holds no reference to the env that made it.
  std::function<void(const double* goal, double* out)> goal_observation;
  // Goals the training distribution never holds (the seed's Theorem 1 study: train on part of
  // the maze, evaluate on the rest). Training resets draw no goal inside these boxes, and the
  // replay relabels no transition toward one (ReplayBuffer), so no learner is ever trained
  // toward such a goal; the agent may still pass through them, and a planner may hand out a
  // waypoint there while acting. Empty for most tasks.
  std::vector<GoalBox> held_out_goals;
};

struct GoalObs {
  Vec observation;
  Vec achieved_goal;
  Vec desired_goal;
};

struct StepInfo {
  bool is_success = false;
  double distance = 0;   // ||achieved - desired||
  bool flipped = false;  // upside down after this step (EnvSpec::can_flip envs only)
};

struct StepResult {
  GoalObs obs;
  double reward = 0;
  bool terminated = false;  // success (the episode's task is done)
  bool truncated = false;   // time limit reached
  StepInfo info;
};

// Which start/goal distribution reset() uses.
enum class ResetMode {
  kTrain,  // the training distributions (e.g. uniform over free space)
  kEval,   // the evaluation protocol's start and goal (small start noise only)
};

// What a map of an env shows besides its maze's walls, as world (x, y) rectangles.
struct MapFeatures {
  std::vector<Rect> chasms;  // free cells with no floor (AntFall): the ant falls in
  std::vector<Rect> blocks;  // movable blocks where every episode starts them (AntPush, AntFall)
};

class GoalEnv {
 public:
  virtual ~GoalEnv() = default;
  virtual const EnvSpec& spec() const = 0;
  // Reseeds the env's own stream, then samples start and goal for the given mode.
  virtual GoalObs reset(uint64_t seed, ResetMode mode) = 0;
  // Continues the env's own stream (no reseed).
  virtual GoalObs reset(ResetMode mode) = 0;
  // action: act_dim values, clipped to [-1, 1]
  virtual StepResult step(const Vec& action) = 0;
  // Vectorized reward: achieved and desired are n x goal_dim, row-major; out gets n rewards.
  virtual void compute_reward(const double* achieved, const double* desired, int n,
                              double* out) const;
  // The maze this env was built from, or nullptr.
  virtual const MazeSpec* maze() const { return nullptr; }
  // Chasms and movable blocks, for pictures (`dgrl graph export`); none for most envs.
  virtual MapFeatures map_features() const { return {}; }
  // The generated MJCF, if the env is MuJoCo-based.
  virtual std::string mjcf() const { return {}; }
  // The env's own random stream, for checkpoints. Checkpoints are taken between episodes, so
  // this plus the constructor arguments is the env's whole state there.
  virtual std::string rng_state() const = 0;
  virtual void set_rng_state(const std::string& s) = 0;
};

// Reward of one (achieved, desired) pair under an EnvSpec's reward definition.
double goal_reward(const EnvSpec& spec, const double* achieved, const double* desired);
// Whether goal (goal_dim values) lies in one of spec.held_out_goals.
bool is_held_out(const EnvSpec& spec, const double* goal);
// The same reward with another reach test: only the first `dims` components (0: all), and
// either the Euclidean distance or every component on its own (per_component) against
// spec.success_threshold. Dense rewards stay -(Euclidean distance over those components).
double goal_reward(const EnvSpec& spec, const double* achieved, const double* desired, int dims,
                   bool per_component);

// The action index of a discrete env's action (EnvSpec::num_actions > 0): action[0] as an int.
// Throws dgrl::Error naming the env when the action is not one integral value in
// [0, num_actions).
int discrete_action(const EnvSpec& spec, const Vec& action);

}  // namespace dgrl
