#pragma once
// PointMazeEnv: a point mass (two slide joints) driven by two motors through a maze built from a
// MazeSpec, simulated with MuJoCo. Goal-conditioned in the Gymnasium goal-env convention:
//   observation   [x, y, vx, vy]
//   achieved_goal [x, y]
//   desired_goal  [gx, gy]
// One env step is frame_skip (5) MuJoCo steps of 0.01 s = 0.05 s.
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/maze_spec.h"
#include "core/rng.h"
#include "envs/mujoco_env.h"

struct mjModel_;
struct mjData_;

namespace dgrl {

// One evaluation task: the point starts near `start` and must reach `goal` (world coordinates).
struct PointMazeTask {
  std::array<double, 2> start{{0, 0}};
  std::array<double, 2> goal{{0, 0}};
};

// How training episodes pick their start (goals are uniform over the free space outside
// PointMazeProtocol::held_out_goals).
enum class TrainStart {
  kUniformFree,  // uniform over free space, like the goal
  kEvalStart,    // a uniformly drawn eval task's start plus the eval start noise (HRAC's setting)
};

// The protocol: everything besides the maze that defines the task and its reported numbers.
struct PointMazeProtocol {
  std::string name;                // registry name, becomes EnvSpec::name
  double success_threshold = 0.5;  // success iff ||achieved - desired|| <= threshold
  int max_episode_steps = 300;     // truncated at this step
  bool sparse_reward = true;       // sparse: 0 / -1; dense: -distance
  // Eval episodes cycle through these: the i-th eval reset since the last seeded reset uses
  // task i mod n. Must be non-empty; starts and goals must be free for the point.
  std::vector<PointMazeTask> eval_tasks;
  double eval_start_noise = 0.1;  // eval start = task start + U(-noise, noise) per axis
  TrainStart train_start = TrainStart::kUniformFree;
  // Training goals are never drawn inside these (x, y) boxes (EnvSpec::held_out_goals); eval
  // tasks may put their goals there. Empty: goals uniform over all free space.
  std::vector<GoalBox> held_out_goals;
};

class PointMazeEnv : public GoalEnv, public MujocoEnv {
 public:
  // Physics constants, fixed so that every run of a task sees the same dynamics.
  static constexpr double kTimestep = 0.01;  // MuJoCo step (s), Euler integrator
  static constexpr int kFrameSkip = 5;       // MuJoCo steps per env step: 0.05 s per step
  static constexpr double kRadius = 0.25;    // point sphere radius (m)
  static constexpr double kMass = 1.0;       // point mass (kg)
  // Terminal speed is gear / damping = 3 m/s per axis at |u| = 1; the velocity time constant is
  // mass / damping = 0.2 s, so the point reaches 78% of it within 0.3 s.
  static constexpr double kDamping = 5.0;  // joint damping (N s / m)
  static constexpr double kGear = 15.0;    // motor force at |ctrl| = 1 (N)
  static constexpr double kMaxSpeed = kGear / kDamping;
  // Training samples keep this much clearance beyond the radius from every wall.
  static constexpr double kSampleMargin = 0.1;

  // Builds the MJCF from the maze and loads it; throws dgrl::Error if the protocol is invalid
  // (no eval task, a task point inside a wall, non-positive threshold or time limit) or MuJoCo
  // rejects the model.
  PointMazeEnv(MazeSpec maze, PointMazeProtocol protocol);
  ~PointMazeEnv() override;
  PointMazeEnv(PointMazeEnv&&) noexcept;
  PointMazeEnv& operator=(PointMazeEnv&&) noexcept;
  PointMazeEnv(const PointMazeEnv&) = delete;
  PointMazeEnv& operator=(const PointMazeEnv&) = delete;

  const EnvSpec& spec() const override { return spec_; }
  // Reseeds the stream AND restarts the eval task cycle at task 0, so the env's state after a
  // seeded reset depends only on (seed, mode).
  GoalObs reset(uint64_t seed, ResetMode mode) override;
  // Continues the stream; an eval reset moves on to the next eval task.
  GoalObs reset(ResetMode mode) override;
  // Clips the action to [-1, 1]; throws dgrl::Error on a wrong size, a non-finite value, or a
  // step before the first reset. terminated = success, truncated = steps >= max_episode_steps.
  StepResult step(const Vec& action) override;
  const MazeSpec* maze() const override { return &maze_; }
  std::string mjcf() const override { return mjcf_; }
  // "<mt19937_64 state>|<eval episode counter>"
  std::string rng_state() const override;
  void set_rng_state(const std::string& s) override;

  const PointMazeProtocol& protocol() const { return protocol_; }
  // Seconds of simulated time per env step.
  double dt() const override { return kTimestep * kFrameSkip; }
  // MujocoEnv: the model and state (for renderers and tests), the body "point", the goal.
  const mjModel_* model() const override { return model_.get(); }
  mjData_* data() override { return data_.get(); }
  const mjData_* data() const override { return data_.get(); }
  std::string agent_body() const override { return "point"; }
  Vec desired_goal() const override { return started_ ? Vec{goal_[0], goal_[1]} : Vec{}; }
  // Steps taken in the current episode.
  int episode_steps() const { return steps_; }
  // The MJCF this env would generate for a maze (used by the constructor and by tools).
  static std::string build_mjcf(const MazeSpec& maze, const std::string& model_name);

 private:
  struct ModelDeleter {
    void operator()(mjModel_* m) const;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const;
  };

  // A point uniform over free space with kRadius + kSampleMargin clearance.
  std::array<double, 2> sample_free();
  // sample_free() redrawn until it lies outside every held-out goal box.
  std::array<double, 2> sample_training_goal();
  GoalObs start_episode(ResetMode mode);
  GoalObs observe() const;

  MazeSpec maze_;
  PointMazeProtocol protocol_;
  EnvSpec spec_;
  std::string mjcf_;
  std::unique_ptr<mjModel_, ModelDeleter> model_;
  std::unique_ptr<mjData_, DataDeleter> data_;
  Rng rng_;
  uint64_t eval_episodes_ = 0;  // eval resets since the last seeded reset
  std::vector<std::array<int, 2>> free_cells_;
  std::array<double, 2> goal_{{0, 0}};
  int steps_ = 0;
  bool started_ = false;
};

// One-line protocol description (EnvSpec::protocol) for a maze and protocol.
std::string describe_protocol(const MazeSpec& maze, const PointMazeProtocol& protocol);

}  // namespace dgrl
