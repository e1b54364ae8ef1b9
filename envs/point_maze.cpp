#include "envs/point_maze.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "core/error.h"
#include "envs/mujoco_util.h"

namespace dgrl {
namespace {

std::string num(double v) { return mj_num(v); }

std::string xy(const std::array<double, 2>& p) { return "(" + num(p[0]) + ", " + num(p[1]) + ")"; }

}  // namespace

void PointMazeEnv::ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }
void PointMazeEnv::DataDeleter::operator()(mjData_* d) const { mj_deleteData(d); }

std::string PointMazeEnv::build_mjcf(const MazeSpec& maze, const std::string& model_name) {
  // Collision bits: walls have contype 1 / conaffinity 0, the point contype 0 / conaffinity 1, the
  // floor 0 / 0. A pair collides iff (a.contype & b.conaffinity) | (b.contype & a.conaffinity), so
  // only point-vs-wall contacts exist: the point never touches the floor (no friction from it) and
  // walls never collide with each other. condim 1 makes wall contacts frictionless, so the point
  // slides along a wall instead of sticking to it while it pushes into it.
  const Rect b = maze.bounds();
  const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
  const double hx = 0.5 * (b.x_max - b.x_min), hy = 0.5 * (b.y_max - b.y_min);
  const double hz = 0.5 * maze.wall_height;
  std::ostringstream x;
  x << "<mujoco model=\"" << xml_escape(model_name) << "\">\n"
    << "  <compiler angle=\"radian\"/>\n"
    << "  <option timestep=\"" << num(kTimestep) << "\" integrator=\"Euler\"/>\n"
    << "  <worldbody>\n"
    << "    <light pos=\"" << num(cx) << " " << num(cy) << " " << num(4 * std::max(hx, hy))
    << "\" dir=\"0 0 -1\" directional=\"true\"/>\n"
    << "    <geom name=\"floor\" type=\"plane\" pos=\"" << num(cx) << " " << num(cy)
    << " 0\" size=\"" << num(hx) << " " << num(hy)
    << " 0.1\" contype=\"0\" conaffinity=\"0\" rgba=\"0.85 0.85 0.8 1\"/>\n";
  int k = 0;
  for (const Rect& r : maze.wall_rects()) {
    x << "    <geom name=\"wall" << k++ << "\" type=\"box\" pos=\""
      << num(0.5 * (r.x_min + r.x_max)) << " " << num(0.5 * (r.y_min + r.y_max)) << " " << num(hz)
      << "\" size=\"" << num(0.5 * (r.x_max - r.x_min)) << " " << num(0.5 * (r.y_max - r.y_min))
      << " " << num(hz)
      << "\" contype=\"1\" conaffinity=\"0\" condim=\"1\" rgba=\"0.4 0.4 0.5 1\"/>\n";
  }
  // The body sits at the world origin (raised by its radius), so qpos is the world (x, y).
  // Gravity acts only along z, which has no degree of freedom, so it never moves the point.
  x << "    <body name=\"point\" pos=\"0 0 " << num(kRadius) << "\">\n"
    << "      <joint name=\"x\" type=\"slide\" axis=\"1 0 0\" damping=\"" << num(kDamping)
    << "\"/>\n"
    << "      <joint name=\"y\" type=\"slide\" axis=\"0 1 0\" damping=\"" << num(kDamping)
    << "\"/>\n"
    << "      <geom name=\"point\" type=\"sphere\" size=\"" << num(kRadius) << "\" mass=\""
    << num(kMass) << "\" contype=\"0\" conaffinity=\"1\" condim=\"1\" rgba=\"0.9 0.3 0.2 1\"/>\n"
    << "    </body>\n"
    << "  </worldbody>\n"
    << "  <actuator>\n"
    << "    <motor name=\"ux\" joint=\"x\" gear=\"" << num(kGear)
    << "\" ctrllimited=\"true\" ctrlrange=\"-1 1\"/>\n"
    << "    <motor name=\"uy\" joint=\"y\" gear=\"" << num(kGear)
    << "\" ctrllimited=\"true\" ctrlrange=\"-1 1\"/>\n"
    << "  </actuator>\n"
    << "</mujoco>\n";
  return x.str();
}

std::string describe_protocol(const MazeSpec& maze, const PointMazeProtocol& p) {
  std::ostringstream s;
  s << p.name << ": maze '" << maze.name << "' (" << maze.rows() << "x" << maze.cols()
    << " cells of " << num(maze.cell_size) << " m); point radius " << num(PointMazeEnv::kRadius)
    << ", max speed " << num(PointMazeEnv::kMaxSpeed) << " m/s, dt "
    << num(PointMazeEnv::kTimestep * PointMazeEnv::kFrameSkip) << " s; train: start "
    << (p.train_start == TrainStart::kUniformFree ? "uniform over free space"
                                                  : "a random eval task's start + noise")
    << ", goal uniform over free space";
  for (const auto& b : p.held_out_goals)
    s << " outside [" << num(b.low[0]) << ", " << num(b.high[0]) << "] x [" << num(b.low[1]) << ", "
      << num(b.high[1]) << "]";
  s << "; eval: ";
  if (p.eval_tasks.size() == 1) {
    s << "start " << xy(p.eval_tasks[0].start) << " + U(+-" << num(p.eval_start_noise)
      << ") per axis, goal " << xy(p.eval_tasks[0].goal);
  } else {
    s << p.eval_tasks.size() << " tasks cycled (episode i after a seeded reset uses task i mod "
      << p.eval_tasks.size() << "), start + U(+-" << num(p.eval_start_noise) << ") per axis:";
    for (size_t i = 0; i < p.eval_tasks.size(); ++i)
      s << (i ? "," : "") << " " << xy(p.eval_tasks[i].start) << "->" << xy(p.eval_tasks[i].goal);
  }
  s << "; success ||achieved-desired|| <= " << num(p.success_threshold) << "; "
    << (p.sparse_reward ? "sparse reward 0/-1" : "dense reward -distance") << "; "
    << p.max_episode_steps << " steps";
  return s.str();
}

PointMazeEnv::PointMazeEnv(MazeSpec maze, PointMazeProtocol protocol)
    : maze_(std::move(maze)), protocol_(std::move(protocol)) {
  const std::string& name = protocol_.name;
  if (protocol_.eval_tasks.empty())
    throw Error(name + ": protocol has no eval task (give at least one start/goal pair)");
  if (!(protocol_.success_threshold > 0)) throw Error(name + ": success_threshold must be > 0");
  if (protocol_.max_episode_steps <= 0) throw Error(name + ": max_episode_steps must be > 0");
  if (!(protocol_.eval_start_noise >= 0)) throw Error(name + ": eval_start_noise must be >= 0");
  for (size_t i = 0; i < protocol_.eval_tasks.size(); ++i) {
    const PointMazeTask& t = protocol_.eval_tasks[i];
    for (const auto* p : {&t.start, &t.goal}) {
      if (!maze_.point_free((*p)[0], (*p)[1], kRadius)) {
        throw Error(name + ": eval task " + std::to_string(i) + " " +
                    (p == &t.start ? "start " : "goal ") + xy(*p) + " overlaps a wall of maze '" +
                    maze_.source + "' (use a free cell's centre)");
      }
    }
  }
  for (size_t i = 0; i < protocol_.held_out_goals.size(); ++i) {
    const GoalBox& b = protocol_.held_out_goals[i];
    if (b.low.size() != 2 || b.high.size() != 2 || !(b.low[0] <= b.high[0]) ||
        !(b.low[1] <= b.high[1]))
      throw Error(name + ": held-out goal box " + std::to_string(i) +
                  " must be two (x, y) corners with low <= high");
  }
  free_cells_ = maze_.free_cells();

  spec_.name = name;
  spec_.obs_dim = 4;
  spec_.goal_dim = 2;
  spec_.achieved_in_obs = 0;  // (x, y, vx, vy)
  spec_.act_dim = 2;
  const Rect b = maze_.bounds();
  const double cx = 0.5 * (b.x_min + b.x_max), cy = 0.5 * (b.y_min + b.y_max);
  spec_.obs_offset = {cx, cy, 0.0, 0.0};
  spec_.obs_scale = {0.5 * (b.x_max - b.x_min), 0.5 * (b.y_max - b.y_min), kMaxSpeed, kMaxSpeed};
  spec_.goal_low = {b.x_min, b.y_min};
  spec_.goal_high = {b.x_max, b.y_max};
  spec_.max_episode_steps = protocol_.max_episode_steps;
  spec_.success_threshold = protocol_.success_threshold;
  spec_.sparse_reward = protocol_.sparse_reward;
  spec_.protocol = describe_protocol(maze_, protocol_);
  spec_.held_out_goals = protocol_.held_out_goals;

  mjcf_ = build_mjcf(maze_, name.empty() ? maze_.name : name);
  model_.reset(load_mjcf(mjcf_, name.empty() ? maze_.name : name));
  data_.reset(mj_makeData(model_.get()));
  if (!data_) throw Error(name + ": MuJoCo could not allocate mjData");
}

PointMazeEnv::~PointMazeEnv() = default;
PointMazeEnv::PointMazeEnv(PointMazeEnv&&) noexcept = default;
PointMazeEnv& PointMazeEnv::operator=(PointMazeEnv&&) noexcept = default;

std::array<double, 2> PointMazeEnv::sample_training_goal() {
  // Rejection keeps the draw uniform over what is left; the cap turns boxes that cover the
  // whole maze into an error instead of a hang.
  for (int attempt = 0; attempt < 100000; ++attempt) {
    auto g = sample_free();
    if (!is_held_out(spec_, g.data())) return g;
  }
  throw Error(protocol_.name + ": the held-out goal boxes cover all free space of maze '" +
              maze_.source + "'; hold out less");
}

std::array<double, 2> PointMazeEnv::sample_free() {
  const double half = 0.5 * maze_.cell_size;
  // Cell first, then a point in it: every free cell is equally likely whatever extra walls
  // cover. Rejection keeps the point clear of walls; cells are at least one radius wide in
  // practice, so this ends fast, and the cap turns a maze with no usable space into an error.
  for (int attempt = 0; attempt < 100000; ++attempt) {
    const auto& c = free_cells_[rng_.index(free_cells_.size())];
    auto ctr = maze_.cell_center(c[0], c[1]);
    double x = rng_.uniform(ctr[0] - half, ctr[0] + half);
    double y = rng_.uniform(ctr[1] - half, ctr[1] + half);
    if (maze_.point_free(x, y, kRadius + kSampleMargin)) return {{x, y}};
  }
  throw Error(protocol_.name + ": maze '" + maze_.source +
              "' has no free space for the point (radius " + num(kRadius) + " + margin " +
              num(kSampleMargin) + "); widen the corridors");
}

GoalObs PointMazeEnv::reset(uint64_t seed, ResetMode mode) {
  rng_ = Rng(seed);
  eval_episodes_ = 0;
  return start_episode(mode);
}

GoalObs PointMazeEnv::reset(ResetMode mode) { return start_episode(mode); }

GoalObs PointMazeEnv::start_episode(ResetMode mode) {
  std::array<double, 2> start{};
  const auto& tasks = protocol_.eval_tasks;
  auto noisy = [&](const std::array<double, 2>& p) -> std::array<double, 2> {
    const double n = protocol_.eval_start_noise;
    double dx = rng_.uniform(-n, n);
    double dy = rng_.uniform(-n, n);
    return {{p[0] + dx, p[1] + dy}};
  };
  if (mode == ResetMode::kEval) {
    const PointMazeTask& t = tasks[eval_episodes_ % tasks.size()];
    ++eval_episodes_;
    start = noisy(t.start);
    goal_ = t.goal;
  } else {
    if (protocol_.train_start == TrainStart::kUniformFree) {
      start = sample_free();
    } else {
      start = noisy(tasks[rng_.index(tasks.size())].start);
    }
    goal_ = sample_training_goal();
  }
  mjModel* m = model_.get();
  mjData* d = data_.get();
  mj_resetData(m, d);
  d->qpos[0] = start[0];
  d->qpos[1] = start[1];
  mj_forward(m, d);
  steps_ = 0;
  started_ = true;
  return observe();
}

GoalObs PointMazeEnv::observe() const {
  const mjData* d = data_.get();
  GoalObs o;
  o.observation = {d->qpos[0], d->qpos[1], d->qvel[0], d->qvel[1]};
  o.achieved_goal = {d->qpos[0], d->qpos[1]};
  o.desired_goal = {goal_[0], goal_[1]};
  return o;
}

StepResult PointMazeEnv::step(const Vec& action) {
  if (!started_) throw Error(protocol_.name + ": step() before reset() (call reset first)");
  if (action.size() != 2) {
    throw Error(protocol_.name + ": action has " + std::to_string(action.size()) +
                " values, expected 2");
  }
  mjModel* m = model_.get();
  mjData* d = data_.get();
  for (int i = 0; i < 2; ++i) {
    double a = action[static_cast<size_t>(i)];
    // a NaN would propagate into the physics state and silently ruin the rest of the episode
    if (!std::isfinite(a))
      throw Error(protocol_.name + ": action[" + std::to_string(i) + "] is not finite");
    d->ctrl[i] = std::clamp(a, -1.0, 1.0);
  }
  for (int k = 0; k < kFrameSkip; ++k) mj_step(m, d);
  ++steps_;

  StepResult r;
  r.obs = observe();
  const double ex = r.obs.achieved_goal[0] - goal_[0], ey = r.obs.achieved_goal[1] - goal_[1];
  r.info.distance = std::sqrt(ex * ex + ey * ey);
  r.info.is_success = r.info.distance <= protocol_.success_threshold;
  r.reward = goal_reward(spec_, r.obs.achieved_goal.data(), r.obs.desired_goal.data());
  r.terminated = r.info.is_success;
  r.truncated = steps_ >= protocol_.max_episode_steps;
  return r;
}

std::string PointMazeEnv::rng_state() const { return env_rng_state(rng_, eval_episodes_); }

void PointMazeEnv::set_rng_state(const std::string& s) {
  parse_env_rng_state(s, protocol_.name, &rng_, &eval_episodes_);
}

}  // namespace dgrl
