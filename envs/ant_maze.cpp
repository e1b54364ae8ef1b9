#include "envs/ant_maze.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iterator>
#include <sstream>

#include "core/error.h"
#include "envs/ant_maze_detail.h"
#include "envs/mujoco_util.h"

namespace dgrl {
namespace {

using namespace ant_maze_detail;

// MuJoCo warnings that mean the step went wrong: MuJoCo resets the state itself on a bad qacc,
// and drops contacts or constraints when its buffers are full.
constexpr int kFatalWarnings[] = {mjWARN_BADQACC, mjWARN_BADQPOS, mjWARN_BADQVEL,
                                  mjWARN_CONTACTFULL, mjWARN_CNSTRFULL};

}  // namespace

void AntMazeEnv::ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }
void AntMazeEnv::DataDeleter::operator()(mjData_* d) const { mj_deleteData(d); }

void AntMazeEnv::validate() const {
  const AntMazeProtocol& p = protocol_;
  const std::string who = p.name + " (protocol '" + p.variant + "')";
  const std::string src = "maze '" + maze_.source + "'";
  if (p.goal_dim != 2 && p.goal_dim != 3)
    throw Error(who + ": goal_dim must be 2 (torso xy) or 3 (torso xyz)");
  if (!(p.success_threshold > 0)) throw Error(who + ": success_threshold must be > 0");
  if (p.max_episode_steps <= 0) throw Error(who + ": max_episode_steps must be > 0");
  if (!(p.joint_noise >= 0)) throw Error(who + ": joint_noise must be >= 0");
  if (!(p.start_clearance >= 0) || !(p.goal_clearance >= 0))
    throw Error(who + ": start_clearance and goal_clearance must be >= 0");
  if (p.eval_tasks.empty())
    throw Error(who + ": protocol has no eval task (give at least one start/goal pair)");
  if (p.goal_dim == 3 && p.train_goal != AntGoal::kEvalGoal)
    throw Error(who + ": train_goal kBox/kFree draws xy goals; use kEvalGoal with goal_dim 3");
  if (p.train_goal == AntGoal::kBox && !(p.train_goal_box.x_min < p.train_goal_box.x_max &&
                                         p.train_goal_box.y_min < p.train_goal_box.y_max))
    throw Error(who + ": train_goal kBox needs train_goal_box with x_min < x_max, y_min < y_max");

  // extras
  if (!(extras_.platform_height >= 0)) throw Error(who + ": platform_height must be >= 0");
  if (!extras_.chasm_cells.empty() && !(extras_.platform_height > 0))
    throw Error(who + ": chasm cells need platform_height > 0 (a chasm in a floor-level maze)");
  for (const auto& c : extras_.chasm_cells) {
    if (maze_.is_wall_cell(c[0], c[1]))
      throw Error(who + ": chasm cell " + cell_str(c) + " is a wall or outside the grid of " + src +
                  " (mark it '.' in the maze file)");
  }
  for (size_t i = 0; i < extras_.blocks.size(); ++i) {
    const AntBlock& b = extras_.blocks[i];
    if (maze_.is_wall_cell(b.cell[0], b.cell[1]))
      throw Error(who + ": block " + std::to_string(i) + " cell " + cell_str(b.cell) +
                  " is a wall or outside the grid of " + src + " (mark it '.' in the maze file)");
    if (!b.move_x && !b.move_y && !b.move_z)
      throw Error(who + ": block " + std::to_string(i) + " moves along no axis (set move_x/y/z)");
    if (b.move_z && !(extras_.platform_height > 0))
      throw Error(who + ": block " + std::to_string(i) +
                  " moves along z but the maze is not raised (set platform_height > 0)");
  }

  // tasks
  for (size_t i = 0; i < p.eval_tasks.size(); ++i) {
    const AntTask& t = p.eval_tasks[i];
    const std::string task = who + ": eval task " + std::to_string(i);
    if (!(t.start.x_min <= t.start.x_max && t.start.y_min <= t.start.y_max))
      throw Error(task + " start box " + rect_str(t.start) + " needs min <= max");
    for (double x : {t.start.x_min, t.start.x_max}) {
      for (double y : {t.start.y_min, t.start.y_max}) {
        if (!maze_.point_free(x, y, kTorsoRadius) || blocked_cell(x, y)) {
          throw Error(task + " start box " + rect_str(t.start) + " overlaps a wall, block or " +
                      "chasm of " + src + " (move it into free space)");
        }
      }
    }
    if (t.goal_low.size() != static_cast<size_t>(p.goal_dim) ||
        t.goal_high.size() != static_cast<size_t>(p.goal_dim))
      throw Error(task + " goal has the wrong size (goal_dim " + std::to_string(p.goal_dim) + ")");
    for (int d = 0; d < p.goal_dim; ++d) {
      if (!(t.goal_low[static_cast<size_t>(d)] <= t.goal_high[static_cast<size_t>(d)]))
        throw Error(task + " goal box needs goal_low <= goal_high");
    }
    // A goal may sit on a wall face (HRAC's AntMazeSparse goal (2, 9) does): it is reachable if
    // some point within the threshold leaves room for the torso.
    const double gx = 0.5 * (t.goal_low[0] + t.goal_high[0]);
    const double gy = 0.5 * (t.goal_low[1] + t.goal_high[1]);
    bool reachable = false;
    for (int r = 0; r <= 4 && !reachable; ++r) {
      const double rad = 0.25 * r * p.success_threshold;
      for (int a = 0; a < 16 && !reachable; ++a) {
        const double th = a * M_PI / 8;
        double x = gx + rad * std::cos(th), y = gy + rad * std::sin(th);
        reachable = maze_.point_free(x, y, kTorsoRadius) && !blocked_cell(x, y);
      }
    }
    if (!reachable) {
      throw Error(task + " goal " + goal_str(t.goal_low, t.goal_high) + " is inside a wall of " +
                  src + ": no point within the threshold " + txt(p.success_threshold) +
                  " leaves room for the torso (move the goal into free space)");
    }
  }
}

AntMazeEnv::AntMazeEnv(MazeSpec maze, AntMazeExtras extras, AntMazeProtocol protocol)
    : maze_(std::move(maze)), extras_(std::move(extras)), protocol_(std::move(protocol)) {
  validate();
  const AntMazeProtocol& p = protocol_;
  spec_.name = p.name;
  spec_.obs_dim = kObsDim;
  spec_.goal_dim = p.goal_dim;
  spec_.achieved_in_obs = 0;  // qpos[0:goal_dim]: torso x, y (and z for AntFall)
  spec_.can_flip = true;
  spec_.act_dim = kActDim;
  const Rect b = maze_.bounds();
  const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
  const double hx = 0.5 * (b.x_max - b.x_min), hy = 0.5 * (b.y_max - b.y_min);
  const double plat = extras_.platform_height;
  // Rough magnitudes, so that normalized observations are O(1): positions span the maze, the
  // torso z spans the floor to the platform top plus a metre, quaternion and joint angles are
  // O(1) already, velocities of a random-action ant stay within a few m/s or rad/s.
  const double zc = 0.5 * plat + 0.5;
  spec_.obs_offset.assign(kObsDim, 0.0);
  spec_.obs_scale.assign(kObsDim, 1.0);
  spec_.obs_offset[0] = cx;
  spec_.obs_offset[1] = cy;
  spec_.obs_offset[2] = zc;
  spec_.obs_scale[0] = hx;
  spec_.obs_scale[1] = hy;
  spec_.obs_scale[2] = zc;
  for (int i = 15; i < 18; ++i) spec_.obs_scale[static_cast<size_t>(i)] = 2.0;
  for (int i = 18; i < 21; ++i) spec_.obs_scale[static_cast<size_t>(i)] = 5.0;
  for (int i = 21; i < 29; ++i) spec_.obs_scale[static_cast<size_t>(i)] = 10.0;
  const double tmax = kTimeScale * p.max_episode_steps;
  spec_.obs_offset[29] = 0.5 * tmax;
  spec_.obs_scale[29] = 0.5 * tmax;
  spec_.goal_low = {b.x_min, b.y_min};
  spec_.goal_high = {b.x_max, b.y_max};
  if (p.goal_dim == 3) {
    spec_.goal_low.push_back(0.0);
    spec_.goal_high.push_back(plat + 1.0);
  }
  spec_.max_episode_steps = p.max_episode_steps;
  spec_.success_threshold = p.success_threshold;
  spec_.sparse_reward = p.sparse_reward;
  spec_.protocol = describe_protocol(maze_, extras_, p);

  mjcf_ = build_mjcf(maze_, extras_, p.name.empty() ? maze_.name : p.name);
  model_.reset(load_mjcf(mjcf_, p.name.empty() ? maze_.name : p.name));
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw Error(p.name + ": MuJoCo could not allocate mjData");
  for (size_t bi = 0; bi < extras_.blocks.size(); ++bi) {
    std::array<int, 3> adr{{-1, -1, -1}};
    for (int a = 0; a < 3; ++a) {
      const std::string jn = "block_" + std::to_string(bi) + "_" + "xyz"[a];
      int j = mj_name2id(model_.get(), mjOBJ_JOINT, jn.c_str());
      if (j >= 0) adr[static_cast<size_t>(a)] = model_->jnt_qposadr[j];
    }
    block_qpos_.push_back(adr);
  }
}

AntMazeEnv::~AntMazeEnv() = default;
AntMazeEnv::AntMazeEnv(AntMazeEnv&&) noexcept = default;
AntMazeEnv& AntMazeEnv::operator=(AntMazeEnv&&) noexcept = default;

int AntMazeEnv::block_qpos(int block, int axis) const {
  if (block < 0 || block >= static_cast<int>(block_qpos_.size()) || axis < 0 || axis > 2) return -1;
  return block_qpos_[static_cast<size_t>(block)][static_cast<size_t>(axis)];
}

MapFeatures AntMazeEnv::map_features() const {
  const double s = maze_.cell_size;
  const auto cell_rect = [&](const std::array<int, 2>& cell, double half) {
    auto c = maze_.cell_center(cell[0], cell[1]);
    return Rect{c[0] - half, c[1] - half, c[0] + half, c[1] + half};
  };
  MapFeatures f;
  for (const auto& cell : extras_.chasm_cells) f.chasms.push_back(cell_rect(cell, 0.5 * s));
  for (const AntBlock& b : extras_.blocks)
    f.blocks.push_back(cell_rect(b.cell, 0.5 * s * kBlockShrink));
  return f;
}

bool AntMazeEnv::blocked_cell(double x, double y) const {
  auto c = maze_.cell_of(x, y);
  for (const auto& k : extras_.chasm_cells)
    if (k == c) return true;
  for (const auto& b : extras_.blocks)
    if (b.cell == c) return true;
  return false;
}

std::array<double, 2> AntMazeEnv::sample_free(const Rect& box, double clearance, const char* what) {
  // Rejection over the box is exactly uniform over its free part (area, not cells), as RIS's
  // sampling over the free rectangles; mazes are at least ~20% free, so this ends fast and the
  // cap turns a box with no usable space into an error.
  for (int attempt = 0; attempt < 100000; ++attempt) {
    double x = rng_.uniform(box.x_min, box.x_max);
    double y = rng_.uniform(box.y_min, box.y_max);
    if (maze_.point_free(x, y, clearance) && !blocked_cell(x, y)) return {{x, y}};
  }
  throw Error(protocol_.name + ": no free space for a training " + what + " in " + rect_str(box) +
              " of maze '" + maze_.source + "' with clearance " + txt(clearance) +
              " (lower the clearance or widen the corridors)");
}

Vec AntMazeEnv::sample_box(const Vec& lo, const Vec& hi) {
  Vec g(lo.size());
  for (size_t i = 0; i < lo.size(); ++i) g[i] = rng_.uniform(lo[i], hi[i]);
  return g;
}

GoalObs AntMazeEnv::reset(uint64_t seed, ResetMode mode) {
  rng_ = Rng(seed);
  eval_episodes_ = 0;
  return start_episode(mode);
}

GoalObs AntMazeEnv::reset(ResetMode mode) { return start_episode(mode); }

GoalObs AntMazeEnv::start_episode(ResetMode mode) {
  const AntMazeProtocol& p = protocol_;
  const auto& tasks = p.eval_tasks;
  // Draw order (task, start, goal, yaw, joint noise) is fixed: the state after a seeded reset is
  // a function of the seed only.
  size_t ti = 0;
  if (mode == ResetMode::kEval && p.eval_order == EvalOrder::kCycle) {
    ti = static_cast<size_t>(eval_episodes_ % tasks.size());
  } else {
    ti = static_cast<size_t>(rng_.index(tasks.size()));
  }
  if (mode == ResetMode::kEval) ++eval_episodes_;
  const AntTask& t = tasks[ti];
  std::array<double, 2> start{};
  if (mode == ResetMode::kTrain && p.train_start == AntStart::kFree) {
    start = sample_free(maze_.bounds(), p.start_clearance, "start");
  } else {
    start[0] = rng_.uniform(t.start.x_min, t.start.x_max);
    start[1] = rng_.uniform(t.start.y_min, t.start.y_max);
  }
  if (mode == ResetMode::kEval || p.train_goal == AntGoal::kEvalGoal) {
    goal_ = sample_box(t.goal_low, t.goal_high);
  } else if (p.train_goal == AntGoal::kBox) {
    const Rect& g = p.train_goal_box;
    goal_ = sample_box({g.x_min, g.y_min}, {g.x_max, g.y_max});
  } else {
    Rect box = is_zero(p.train_goal_box) ? maze_.bounds() : p.train_goal_box;
    auto g = sample_free(box, p.goal_clearance, "goal");
    goal_ = {g[0], g[1]};
  }
  double yaw = 0;
  const bool turn = mode == ResetMode::kTrain && p.train_random_yaw;
  if (turn) yaw = rng_.uniform(-M_PI, M_PI);

  mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  const double n = p.joint_noise;
  for (int i = 0; i < kAntQpos; ++i) d->qpos[i] += rng_.uniform(-n, n);
  for (int i = 0; i < kAntQvel; ++i) d->qvel[i] += n * rng_.normal();
  d->qpos[0] = start[0];
  d->qpos[1] = start[1];
  mju_normalize4(d->qpos + 3);
  if (turn) {
    const mjtNum q_yaw[4] = {std::cos(0.5 * yaw), 0, 0, std::sin(0.5 * yaw)};
    mjtNum q[4];
    mju_mulQuat(q, q_yaw, d->qpos + 3);
    mju_copy4(d->qpos + 3, q);
  }
  mj_forward(m, d);
  steps_ = 0;
  started_ = true;
  return observe();
}

GoalObs AntMazeEnv::observe() const {
  const mjData* d = data_.get();
  GoalObs o;
  o.observation.resize(kObsDim);
  std::copy(d->qpos, d->qpos + kAntQpos, o.observation.begin());
  std::copy(d->qvel, d->qvel + kAntQvel, o.observation.begin() + kAntQpos);
  o.observation[kObsDim - 1] = kTimeScale * steps_;
  o.achieved_goal.assign(d->qpos, d->qpos + protocol_.goal_dim);
  o.desired_goal = goal_;
  return o;
}

StepResult AntMazeEnv::step(const Vec& action) {
  const std::string& name = protocol_.name;
  if (!started_) throw Error(name + ": step() before reset() (call reset first)");
  if (action.size() != static_cast<size_t>(kActDim)) {
    throw Error(name + ": action has " + std::to_string(action.size()) + " values, expected " +
                std::to_string(kActDim));
  }
  mjModel* m = model_.get();
  mjData* d = data_.get();
  for (int i = 0; i < kActDim; ++i) {
    double a = action[static_cast<size_t>(i)];
    // a NaN would propagate into the physics state and silently ruin the rest of the episode
    if (!std::isfinite(a)) throw Error(name + ": action[" + std::to_string(i) + "] is not finite");
    d->ctrl[i] = std::clamp(a, -1.0, 1.0);
  }
  int before[std::size(kFatalWarnings)];
  for (size_t w = 0; w < std::size(kFatalWarnings); ++w)
    before[w] = d->warning[kFatalWarnings[w]].number;
  for (int k = 0; k < kFrameSkip; ++k) mj_step(m, d);
  for (size_t w = 0; w < std::size(kFatalWarnings); ++w) {
    if (d->warning[kFatalWarnings[w]].number != before[w]) {
      throw Error(
          name + ": MuJoCo warning '" +
          std::string(mju_warningText(kFatalWarnings[w], d->warning[kFatalWarnings[w]].lastinfo)) +
          "' at episode step " + std::to_string(steps_ + 1) +
          " (the simulation is unstable; report the seed and actions)");
    }
  }
  ++steps_;

  StepResult r;
  r.obs = observe();
  double d2 = 0;
  for (int i = 0; i < protocol_.goal_dim; ++i) {
    double e = r.obs.achieved_goal[static_cast<size_t>(i)] - goal_[static_cast<size_t>(i)];
    d2 += e * e;
  }
  r.info.distance = std::sqrt(d2);
  r.info.is_success = r.info.distance <= protocol_.success_threshold;
  // The torso's own z axis in the world frame has z component (w^2 - x^2 - y^2 + z^2) / |q|^2
  // for its quaternion (w, x, y, z) = qpos[3:7]; below 0 the ant lies on its back.
  const double* q = d->qpos + 3;
  r.info.flipped = q[0] * q[0] + q[3] * q[3] < q[1] * q[1] + q[2] * q[2];
  r.reward = goal_reward(spec_, r.obs.achieved_goal.data(), r.obs.desired_goal.data());
  r.terminated = r.info.is_success;
  r.truncated = steps_ >= protocol_.max_episode_steps;
  return r;
}

std::string AntMazeEnv::rng_state() const { return env_rng_state(rng_, eval_episodes_); }

void AntMazeEnv::set_rng_state(const std::string& s) {
  parse_env_rng_state(s, protocol_.name, &rng_, &eval_episodes_);
}

}  // namespace dgrl
