#include "envs/key_chest.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "envs/mujoco_util.h"

namespace dgrl {

const std::array<const char*, KeyChestEnv::kRows> KeyChestEnv::kLayout = {{
    "wwwwwwwwwwwwwwwww",  //
    "w               w",  //
    "wB              w",  //
    "wwwwwwwwwwwwww  w",  //
    "w               w",  //
    "w               w",  //
    "wK wwwwwwwwwww  w",  //
    "w               w",  //
    "w               w",  //
    "wwwwwwwwwwwwww  w",  //
    "w               w",  //
    "w      S        w",  //
    "wwwwwwwwwwwwwwwww",  //
}};

namespace {

// HRAC's acts: up, down, left, right as (d_row, d_col)
constexpr int kMoves[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};

std::string describe(const KeyChestSettings& s) {
  std::ostringstream o;
  o << s.name << ": HRAC's KeyChest (discrete/env.py), 13x17 grid, key (6, 1) +1, chest (2, 1) +5 "
    << "with the key (ends the episode); start "
    << (s.random_start ? "uniform over the free cells but the last (HRAC random_start)" : "(11, 7)")
    << "; 4 actions (up, down, left, right), redrawn uniformly with probability "
    << s.random_action_prob << "; obs and goal (row, col, has_key), desired (2, 1, 1); goal "
    << "reward 0 within 0.5 else -1, step reward the task's; " << s.step_limit << " steps";
  return o.str();
}

}  // namespace

bool KeyChestEnv::is_wall(int row, int col) {
  if (row < 0 || row >= kRows || col < 0 || col >= kCols) return true;
  return kLayout[static_cast<size_t>(row)][col] == 'w';
}

std::vector<std::array<int, 2>> KeyChestEnv::free_cells() {
  std::vector<std::array<int, 2>> out;
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c)
      if (!is_wall(r, c)) out.push_back({{r, c}});
  return out;
}

KeyChestEnv::KeyChestEnv(KeyChestSettings settings) : settings_(std::move(settings)) {
  const std::string& n = settings_.name;
  if (settings_.step_limit <= 0) throw Error(n + ": step_limit must be > 0");
  if (!(settings_.random_action_prob >= 0 && settings_.random_action_prob <= 1))
    throw Error(n + ": random_action_prob must be in [0, 1]");
  free_ = free_cells();
  spec_.name = n;
  spec_.obs_dim = 3;
  spec_.goal_dim = 3;
  spec_.act_dim = 1;
  spec_.num_actions = kNumActions;
  spec_.obs_offset = {0.5 * (kRows - 1), 0.5 * (kCols - 1), 0.5};
  spec_.obs_scale = {0.5 * (kRows - 1), 0.5 * (kCols - 1), 0.5};
  spec_.goal_low = {0, 0, 0};
  spec_.goal_high = {kRows - 1.0, kCols - 1.0, 1};
  spec_.max_episode_steps = settings_.step_limit;
  spec_.success_threshold = 0.5;  // the seed's C.3: goal reached within distance 0.5
  spec_.sparse_reward = true;
  spec_.task_reward = true;
  spec_.achieved_in_obs = 0;
  spec_.protocol = describe(settings_);
}

GoalObs KeyChestEnv::reset(uint64_t seed, ResetMode mode) {
  rng_ = Rng(seed);
  return reset(mode);
}

GoalObs KeyChestEnv::reset(ResetMode) { return start_episode(); }

GoalObs KeyChestEnv::start_episode() {
  if (settings_.random_start) {
    // numpy's randint(n_states - 1): every free cell but the last in row-major order
    pos_ = free_[rng_.index(free_.size() - 1)];
  } else {
    pos_ = kStart;
  }
  has_key_ = false;
  steps_ = 0;
  last_action_ = -1;
  started_ = true;
  done_ = false;
  return observe();
}

GoalObs KeyChestEnv::observe() const {
  GoalObs o;
  o.observation = {static_cast<double>(pos_[0]), static_cast<double>(pos_[1]),
                   has_key_ ? 1.0 : 0.0};
  o.achieved_goal = o.observation;
  o.desired_goal = {static_cast<double>(kChest[0]), static_cast<double>(kChest[1]), 1.0};
  return o;
}

StepResult KeyChestEnv::step(const Vec& action) {
  const std::string& n = settings_.name;
  if (!started_) throw Error(n + ": step() before reset() (call reset first)");
  if (done_) throw Error(n + ": step() after the episode ended (call reset)");
  int a = discrete_action(spec_, action);
  if (rng_.uniform() < settings_.random_action_prob) a = static_cast<int>(rng_.index(kNumActions));
  last_action_ = a;
  StepResult r;
  const int nr = pos_[0] + kMoves[a][0], nc = pos_[1] + kMoves[a][1];
  if (!is_wall(nr, nc)) {
    pos_ = {{nr, nc}};
    if (pos_ == kKey && !has_key_) {
      r.reward = kKeyReward;
      has_key_ = true;
    }
    if (pos_ == kChest && has_key_) {
      r.reward = kChestReward;
      r.terminated = true;
    }
  }
  ++steps_;
  r.truncated = steps_ >= settings_.step_limit;
  done_ = r.terminated || r.truncated;
  r.obs = observe();
  r.info.is_success = r.terminated;
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double e = r.obs.achieved_goal[k] - r.obs.desired_goal[k];
    d2 += e * e;
  }
  r.info.distance = std::sqrt(d2);
  return r;
}

void KeyChestEnv::set_state(int row, int col, bool has_key) {
  if (is_wall(row, col))
    throw Error(settings_.name + ": set_state: (" + std::to_string(row) + ", " +
                std::to_string(col) + ") is a wall (give a free cell)");
  pos_ = {{row, col}};
  has_key_ = has_key;
  started_ = true;
  done_ = false;
}

std::string KeyChestEnv::rng_state() const { return env_rng_state(rng_, 0); }

void KeyChestEnv::set_rng_state(const std::string& s) {
  uint64_t unused = 0;
  parse_env_rng_state(s, settings_.name, &rng_, &unused);
}

Picture KeyChestEnv::picture(int cell_px) const {
  if (cell_px < 1 || cell_px > 64)
    throw Error(settings_.name + ": picture cell size " + std::to_string(cell_px) +
                " px is outside 1..64");
  const int p = cell_px;
  Picture pic(kCols * p, kRows * p, {235, 235, 228});
  for (int r = 0; r < kRows; ++r)
    for (int c = 0; c < kCols; ++c)
      if (is_wall(r, c)) pic.fill_rect(c * p, r * p, p, p, {70, 70, 85});
  // the chest brown, the key yellow until taken, the agent red (with a yellow core holding it)
  pic.fill_rect(kChest[1] * p + p / 8, kChest[0] * p + p / 4, p - p / 4, p / 2 + 1, {140, 85, 30});
  if (!has_key_) pic.fill_disc((kKey[1] + 0.5) * p, (kKey[0] + 0.5) * p, 0.3 * p, {230, 190, 0});
  if (started_) {
    const double cx = (pos_[1] + 0.5) * p, cy = (pos_[0] + 0.5) * p;
    pic.fill_disc(cx, cy, 0.4 * p, {210, 40, 40});
    if (has_key_) pic.fill_disc(cx, cy, 0.18 * p, {230, 190, 0});
  }
  return pic;
}

}  // namespace dgrl
