#include "envs/ant_gather.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/maze_spec.h"

namespace dgrl {
namespace {

const char* const kName = "antgather";

std::string txt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Number of cells an object may take: the even-integer grid minus the cells too close to the
// robot's start. The object draw below loops until it finds a free cell, so more objects than
// cells would never end.
int usable_cells(const AntGatherSettings& s) {
  int n = 0;
  for (int i = 0; i < s.activity_range; ++i) {
    for (int j = 0; j < s.activity_range; ++j) {
      const double x = 2.0 * (i - s.activity_range / 2), y = 2.0 * (j - s.activity_range / 2);
      if (!(x * x + y * y < s.robot_object_spacing * s.robot_object_spacing)) ++n;
    }
  }
  return n;
}

const AntGatherSettings& validated(const AntGatherSettings& s) {
  const std::string who = std::string(kName) + ": ";
  if (s.activity_range < 2 || s.activity_range % 2 != 0)
    throw Error(who + "activity_range must be an even integer >= 2 (HRAC: 10), got " +
                std::to_string(s.activity_range));
  if (s.n_apples < 0 || s.n_bombs < 0 || s.n_apples + s.n_bombs < 1)
    throw Error(who + "n_apples and n_bombs must be >= 0 with at least one object");
  if (!(s.robot_object_spacing >= 0)) throw Error(who + "robot_object_spacing must be >= 0");
  if (s.n_apples + s.n_bombs > usable_cells(s))
    throw Error(who + std::to_string(s.n_apples + s.n_bombs) + " objects do not fit the " +
                std::to_string(usable_cells(s)) +
                " cells of the activity range outside robot_object_spacing (use fewer objects)");
  if (!(s.catch_range > 0)) throw Error(who + "catch_range must be > 0");
  if (s.n_bins < 1) throw Error(who + "n_bins must be >= 1");
  if (!(s.sensor_range > 0)) throw Error(who + "sensor_range must be > 0");
  if (!(s.sensor_span > 0 && s.sensor_span <= 2 * M_PI))
    throw Error(who + "sensor_span must be in (0, 2 pi]");
  if (s.max_episode_steps <= 0) throw Error(who + "max_episode_steps must be > 0");
  return s;
}

// The walled square as a maze of 1 m cells: the border cells are exactly HRAC's four wall boxes
// (centres at +-(range + 1), 1 m thick, 2 (range + 1) + 1 long, 1 m high), and the centre cell
// is the start and the world origin.
MazeSpec arena(const AntGatherSettings& s) {
  const int w = s.activity_range + 1, n = 2 * w + 1;
  std::ostringstream y;
  y << "name: " << kName << "\ncell_size: 1.0\nwall_height: 1.0\ngrid:\n";
  for (int i = 0; i < n; ++i) {
    std::string row(static_cast<size_t>(n), '.');
    for (int j = 0; j < n; ++j)
      if (i == 0 || j == 0 || i == n - 1 || j == n - 1) row[static_cast<size_t>(j)] = '#';
    if (i == w) row[static_cast<size_t>(w)] = 'S';
    y << "  - \"" << row << "\"\n";
  }
  return parse_maze(y.str(), "<antgather arena>");
}

// The inner ant's protocol: only the start matters (HRAC's U(-0.1, 0.1) on x, y); its goal,
// threshold and reward are not used.
AntMazeProtocol ant_protocol(const AntGatherSettings& s) {
  AntMazeProtocol p;
  p.name = kName;
  p.variant = "hrac";
  p.goal_dim = 2;
  p.max_episode_steps = s.max_episode_steps;
  const double n = AntGatherEnv::kStartNoise;
  p.eval_tasks = {{Rect{-n, -n, n, n}, {0.0, 0.0}, {0.0, 0.0}}};
  p.train_start = AntStart::kEvalStart;
  p.train_goal = AntGoal::kEvalGoal;
  return p;
}

// Python's float a % b (b > 0): fmod, moved into [0, b) as CPython's float_rem does.
double py_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0) {
    if ((b < 0) != (m < 0)) m += b;
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}

}  // namespace

AntGatherEnv::AntGatherEnv(AntGatherSettings settings)
    : settings_(validated(settings)), ant_(arena(settings_), {}, ant_protocol(settings_)) {
  const AntGatherSettings& s = settings_;
  const EnvSpec& a = ant_.spec();
  const int nb = s.n_bins, na = AntMazeEnv::kAntQpos + AntMazeEnv::kAntQvel;
  spec_.name = kName;
  spec_.obs_dim = na + 2 * nb + 1;
  spec_.goal_dim = 2;
  spec_.act_dim = AntMazeEnv::kActDim;
  // The ant's part as in the mazes (positions over the arena, velocities by their magnitudes);
  // readings in [0, 1] and the time in [0, 0.01 T] map to [-1, 1].
  spec_.obs_offset.assign(a.obs_offset.begin(), a.obs_offset.begin() + na);
  spec_.obs_scale.assign(a.obs_scale.begin(), a.obs_scale.begin() + na);
  spec_.obs_offset.resize(static_cast<size_t>(spec_.obs_dim), 0.5);
  spec_.obs_scale.resize(static_cast<size_t>(spec_.obs_dim), 0.5);
  const double tmax = kTimeScale * s.max_episode_steps;
  spec_.obs_offset.back() = 0.5 * tmax;
  spec_.obs_scale.back() = 0.5 * tmax;
  spec_.goal_low = a.goal_low;
  spec_.goal_high = a.goal_high;
  spec_.max_episode_steps = s.max_episode_steps;
  spec_.success_threshold = 0;
  spec_.sparse_reward = false;
  spec_.task_reward = true;  // apples - bombs; compute_reward gives 0 (see the header)
  spec_.achieved_in_obs = 0;
  spec_.can_flip = true;
  const int r = s.activity_range;
  std::ostringstream p;
  p << kName << ": HRAC's AntGather (HRAC envs/gather_env.py after rllab's GatherEnv, 500-step "
    << "wrapper of envs/__init__.py); HIRO ant (RK4, 0.02 s x 5 = 0.1 s per step, 8 motors in "
    << "[-1, 1], gear 30) in a square walled at +-" << r + 1 << " (1 m walls); " << s.n_apples
    << " apples (+1) and " << s.n_bombs << " bombs (-1) on distinct cells of {" << -r << ", "
    << -r + 2 << ", ..., " << r - 2 << "}^2 with x^2 + y^2 >= " << txt(s.robot_object_spacing)
    << "^2, a new layout each episode, caught within " << txt(s.catch_range)
    << " of the torso, not respawned; start torso U(+-" << txt(kStartNoise)
    << ")^2 with joint noise; obs " << spec_.obs_dim << "-d (qpos[0:15], qvel[0:14], " << nb
    << " apple and " << nb << " bomb readings over " << txt(s.sensor_span) << " rad within "
    << txt(s.sensor_range) << " m, 0.01 t); goal torso xy, desired goal (0, 0) unused; reward "
    << "apples - bombs, never success, terminated when no object is left; " << s.max_episode_steps
    << " steps; train and eval layouts from the same distribution";
  spec_.protocol = p.str();
}

void AntGatherEnv::draw_objects() {
  // HRAC's loops: x = randint(-range / 2, range / 2) * 2, then y, apples before bombs, redrawn
  // when too close to the origin or on a taken cell.
  const AntGatherSettings& s = settings_;
  const int half = s.activity_range / 2;
  const double sp2 = s.robot_object_spacing * s.robot_object_spacing;
  const auto n = static_cast<uint64_t>(s.activity_range);
  objects_.clear();
  const int total = s.n_apples + s.n_bombs;
  while (static_cast<int>(objects_.size()) < total) {
    const double x = 2.0 * (static_cast<int>(objects_rng_.index(n)) - half);
    const double y = 2.0 * (static_cast<int>(objects_rng_.index(n)) - half);
    if (x * x + y * y < sp2) continue;
    const bool taken = std::any_of(objects_.begin(), objects_.end(),
                                   [&](const AntGatherObject& o) { return o.x == x && o.y == y; });
    if (taken) continue;
    objects_.push_back({x, y, static_cast<int>(objects_.size()) < s.n_apples});
  }
}

GoalObs AntGatherEnv::start_episode(uint64_t seed, bool reseed, ResetMode mode) {
  if (reseed) {
    objects_rng_ = Rng(derive_seed(seed, "antgather-objects"));
    ant_.reset(seed, mode);
  } else {
    ant_.reset(mode);
  }
  draw_objects();
  steps_ = 0;
  started_ = true;
  return observe();
}

GoalObs AntGatherEnv::reset(uint64_t seed, ResetMode mode) {
  return start_episode(seed, true, mode);
}

GoalObs AntGatherEnv::reset(ResetMode mode) { return start_episode(0, false, mode); }

double AntGatherEnv::heading(const double* q) {
  // HRAC's get_ori: rot * (0, 1, 0, 0) * rot^-1 with its q_mult, then atan2 of the x, y parts.
  auto mult = [](const double* a, const double* b, double* o) {
    o[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3];
    o[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2];
    o[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1];
    o[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0];
  };
  const double x_axis[4] = {0, 1, 0, 0}, inv[4] = {q[0], -q[1], -q[2], -q[3]};
  double t[4], r[4];
  mult(q, x_axis, t);
  mult(t, inv, r);
  return std::atan2(r[2], r[1]);
}

void AntGatherEnv::readings(const AntGatherSettings& s, const std::vector<AntGatherObject>& objects,
                            double x, double y, double ori, double* apple, double* bomb) {
  std::fill(apple, apple + s.n_bins, 0.0);
  std::fill(bomb, bomb + s.n_bins, 0.0);
  // farthest first, so that a nearer object of the same kind overwrites it in a shared bin
  std::vector<std::pair<double, const AntGatherObject*>> order;
  order.reserve(objects.size());
  for (const auto& o : objects)
    order.emplace_back((o.x - x) * (o.x - x) + (o.y - y) * (o.y - y), &o);
  std::stable_sort(order.begin(), order.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  const double bin_res = s.sensor_span / s.n_bins, half_span = 0.5 * s.sensor_span;
  for (const auto& [d2, o] : order) {
    const double dist = std::sqrt(d2);
    if (dist > s.sensor_range) continue;
    double angle = py_mod(std::atan2(o->y - y, o->x - x) - ori, 2 * M_PI);
    if (angle > M_PI) angle -= 2 * M_PI;
    if (angle < -M_PI) angle += 2 * M_PI;
    if (std::abs(angle) > half_span) continue;
    // angle == +half_span would be bin n_bins (an IndexError in rllab): the last bin here
    const int bin = std::min(static_cast<int>((angle + half_span) / bin_res), s.n_bins - 1);
    (o->apple ? apple : bomb)[bin] = 1.0 - dist / s.sensor_range;
  }
}

GoalObs AntGatherEnv::observe() const {
  const mjData* d = ant_.data();
  const int na = AntMazeEnv::kAntQpos + AntMazeEnv::kAntQvel, nb = settings_.n_bins;
  GoalObs o;
  o.observation.resize(static_cast<size_t>(spec_.obs_dim));
  std::copy(d->qpos, d->qpos + AntMazeEnv::kAntQpos, o.observation.begin());
  std::copy(d->qvel, d->qvel + AntMazeEnv::kAntQvel, o.observation.begin() + AntMazeEnv::kAntQpos);
  double* r = o.observation.data() + na;
  readings(settings_, objects_, d->qpos[0], d->qpos[1], heading(d->qpos + 3), r, r + nb);
  o.observation.back() = kTimeScale * steps_;
  o.achieved_goal = {d->qpos[0], d->qpos[1]};
  o.desired_goal = {0.0, 0.0};
  return o;
}

StepResult AntGatherEnv::step(const Vec& action) {
  if (!started_) throw Error(std::string(kName) + ": step() before reset() (call reset first)");
  const StepResult ant = ant_.step(action);  // clips and checks the action and the physics
  ++steps_;
  const mjData* d = ant_.data();
  const double x = d->qpos[0], y = d->qpos[1];
  const double c2 = settings_.catch_range * settings_.catch_range;
  StepResult r;
  std::vector<AntGatherObject> left;
  left.reserve(objects_.size());
  for (const auto& o : objects_) {
    if ((o.x - x) * (o.x - x) + (o.y - y) * (o.y - y) < c2) {
      r.reward += o.apple ? 1.0 : -1.0;
    } else {
      left.push_back(o);
    }
  }
  objects_ = std::move(left);
  r.obs = observe();
  r.terminated = objects_.empty();
  r.truncated = steps_ >= settings_.max_episode_steps;
  r.info.is_success = false;
  r.info.distance = 0;
  r.info.flipped = ant.info.flipped;
  return r;
}

void AntGatherEnv::compute_reward(const double*, const double*, int n, double* out) const {
  std::fill(out, out + n, 0.0);
}

std::string AntGatherEnv::rng_state() const {
  return ant_.rng_state() + "#" + objects_rng_.state();
}

void AntGatherEnv::set_rng_state(const std::string& s) {
  const size_t at = s.find('#');
  if (at == std::string::npos)
    throw Error(std::string(kName) +
                ": rng state has no '#' between the ant's and the layout's streams (expected "
                "the text of rng_state())");
  Rng layout;
  try {
    layout.set_state(s.substr(at + 1));
  } catch (const std::exception&) {
    throw Error(std::string(kName) + ": malformed layout stream in rng state");
  }
  ant_.set_rng_state(s.substr(0, at));  // throws, leaving the state unchanged, on a bad ant part
  objects_rng_ = layout;
}

}  // namespace dgrl
