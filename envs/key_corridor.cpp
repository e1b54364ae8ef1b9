#include "envs/key_corridor.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "envs/mujoco_util.h"

namespace dgrl {
namespace {

// RoomGrid's Room: door positions and doors in the order right, down, left, up
struct Room {
  int top_x = 0, top_y = 0, size = 0;
  std::array<int, 4> neighbor{{-1, -1, -1, -1}};  // room index
  std::array<std::array<int, 2>, 4> door_pos{};
  std::array<bool, 4> has_door_pos{{false, false, false, false}};
  std::array<bool, 4> door{{false, false, false, false}};  // a door (or a removed wall) there
  bool locked = false;
};

class Generator {
 public:
  Generator(const KeyCorridorSettings& s, Rng& rng) : s_(s), rng_(rng) {}

  KeyCorridorLevel run() {
    const int rs = s_.room_size, rows = s_.num_rows, cols = kCols;
    KeyCorridorLevel L;
    MiniGridWorld& w = L.world;
    w = MiniGridWorld((rs - 1) * cols + 1, (rs - 1) * rows + 1);
    w_ = &w;
    // RoomGrid._gen_grid
    rooms_.assign(static_cast<size_t>(rows * cols), Room{});
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < cols; ++i) {
        Room& r = room(i, j);
        r.top_x = i * (rs - 1);
        r.top_y = j * (rs - 1);
        r.size = rs;
        w.wall_rect(r.top_x, r.top_y, rs, rs);
      }
    for (int j = 0; j < rows; ++j)
      for (int i = 0; i < cols; ++i) {
        Room& r = room(i, j);
        const int xl = r.top_x + 1, yl = r.top_y + 1;
        const int xm = r.top_x + r.size - 1, ym = r.top_y + r.size - 1;
        if (i < cols - 1) set_pos(r, 0, j * cols + i + 1, {{xm, rand_int(yl, ym)}});
        if (j < rows - 1) set_pos(r, 1, (j + 1) * cols + i, {{rand_int(xl, xm), ym}});
        if (i > 0) set_pos(r, 2, j * cols + i - 1, room(i - 1, j).door_pos[0]);
        if (j > 0) set_pos(r, 3, (j - 1) * cols + i, room(i, j - 1).door_pos[1]);
      }
    w.agent_x = (cols / 2) * (rs - 1) + rs / 2;
    w.agent_y = (rows / 2) * (rs - 1) + rs / 2;
    w.dir = 0;
    // KeyCorridorEnv._gen_grid
    for (int j = 1; j < rows; ++j) remove_top_wall(1, j);
    L.locked_row = rand_int(0, rows);
    L.door_color = rand_color();
    L.door = add_door(2, L.locked_row, 2, L.door_color, true);
    L.ball_color = rand_color();
    L.ball = place_in_room(2, L.locked_row, {kMgBall, L.ball_color, 0});
    const int key_row = rand_int(0, rows);
    L.key = place_in_room(0, key_row, {kMgKey, L.door_color, 0});
    place_agent(1, rows / 2);
    L.extra_doors = connect_all();
    return L;
  }

 private:
  static constexpr int kCols = 3;  // RoomGrid's num_cols default, which KeyCorridor keeps

  Room& room(int i, int j) { return rooms_[static_cast<size_t>(j * kCols + i)]; }
  int rand_int(int lo, int hi) { return lo + static_cast<int>(rng_.index(hi - lo)); }
  uint8_t rand_color() { return kMgColorNames[rng_.index(kMgColorNames.size())]; }
  static void set_pos(Room& r, int k, int neighbor, std::array<int, 2> pos) {
    r.neighbor[k] = neighbor;
    r.door_pos[k] = pos;
    r.has_door_pos[k] = true;
  }

  // RoomGrid.remove_wall(i, j, 3): the wall above room (i, j), corners kept
  void remove_top_wall(int i, int j) {
    Room& r = room(i, j);
    for (int k = 1; k < r.size - 1; ++k) w_->at(r.top_x + k, r.top_y) = MgCell{};
    r.door[3] = true;
    rooms_[static_cast<size_t>(r.neighbor[3])].door[1] = true;
  }

  std::array<int, 2> add_door(int i, int j, int k, uint8_t color, bool locked) {
    Room& r = room(i, j);
    if (r.door[k]) throw Error("minigrid: add_door: door already exists");
    r.locked = locked;  // RoomGrid sets the flag from this door, as MiniGrid does
    const auto pos = r.door_pos[k];
    w_->at(pos[0], pos[1]) = {kMgDoor, color, static_cast<uint8_t>(locked ? kMgLocked : kMgClosed)};
    r.door[k] = true;
    rooms_[static_cast<size_t>(r.neighbor[k])].door[(k + 2) % 4] = true;
    return pos;
  }

  // MiniGridEnv.place_obj over the room's rectangle (walls included, so they are rejected as
  // occupied), with RoomGrid's reject_next_to; obj.type kMgEmpty places nothing (the agent).
  std::array<int, 2> place_obj(const Room& r, MgCell obj, bool reject_near_agent) {
    MiniGridWorld& w = *w_;
    for (int tries = 0;; ++tries) {
      if (tries > 1000)
        throw Error("minigrid: rejection sampling failed in place_obj (max_tries 1000)");
      const int x = rand_int(r.top_x, std::min(r.top_x + r.size, w.width));
      const int y = rand_int(r.top_y, std::min(r.top_y + r.size, w.height));
      if (!w.empty(x, y)) continue;
      if (x == w.agent_x && y == w.agent_y) continue;
      if (reject_near_agent && std::abs(x - w.agent_x) + std::abs(y - w.agent_y) < 2) continue;
      if (obj.type != kMgEmpty) w.at(x, y) = obj;
      return {{x, y}};
    }
  }

  std::array<int, 2> place_in_room(int i, int j, MgCell obj) {
    return place_obj(room(i, j), obj, true);
  }

  // RoomGrid.place_agent: random cell and direction until the cell in front is empty or a wall
  void place_agent(int i, int j) {
    MiniGridWorld& w = *w_;
    for (;;) {
      w.agent_x = w.agent_y = -1;
      const auto pos = place_obj(room(i, j), MgCell{}, false);
      w.agent_x = pos[0];
      w.agent_y = pos[1];
      w.dir = rand_int(0, 4);
      const auto f = w.front();
      const MgCell& c = w.at(f[0], f[1]);
      if (c.type == kMgEmpty || c.type == kMgWall) return;
    }
  }

  int connect_all() {
    MiniGridWorld& w = *w_;
    const int rs1 = s_.room_size - 1;
    const int start = (w.agent_y / rs1) * kCols + w.agent_x / rs1;
    int added = 0;
    for (int iters = 0;; ++iters) {
      if (iters > 5000) throw Error("minigrid: connect_all failed (over 5000 tries)");
      // find_reach: rooms joined by doors (any state) or removed walls
      std::vector<bool> reach(rooms_.size(), false);
      std::vector<int> stack = {start};
      size_t n = 0;
      while (!stack.empty()) {
        const int k = stack.back();
        stack.pop_back();
        if (reach[static_cast<size_t>(k)]) continue;
        reach[static_cast<size_t>(k)] = true;
        ++n;
        for (int d = 0; d < 4; ++d)
          if (rooms_[static_cast<size_t>(k)].door[d])
            stack.push_back(rooms_[static_cast<size_t>(k)].neighbor[d]);
      }
      if (n == rooms_.size()) return added;
      const int i = rand_int(0, kCols), j = rand_int(0, s_.num_rows), k = rand_int(0, 4);
      Room& r = room(i, j);
      if (!r.has_door_pos[k] || r.door[k]) continue;
      if (r.locked || rooms_[static_cast<size_t>(r.neighbor[k])].locked) continue;
      const uint8_t color = kMgColorNames[rng_.index(kMgColorNames.size())];
      add_door(i, j, k, color, false);
      ++added;
    }
  }

  const KeyCorridorSettings& s_;
  Rng& rng_;
  MiniGridWorld* w_ = nullptr;
  std::vector<Room> rooms_;
};

}  // namespace

KeyCorridorLevel generate_key_corridor(const KeyCorridorSettings& s, Rng& rng) {
  return Generator(s, rng).run();
}

KeyCorridorEnv::KeyCorridorEnv(KeyCorridorSettings settings) : settings_(std::move(settings)) {
  const std::string& n = settings_.name;
  if (settings_.room_size < 4)
    throw Error(n + ": room_size must be >= 4 (a 2x2 room interior holds the objects)");
  if (settings_.num_rows < 1) throw Error(n + ": num_rows must be >= 1");
  if (settings_.max_steps < 0) throw Error(n + ": max_steps must be >= 0 (0: 30 * room_size^2)");
  max_steps_ = settings_.max_steps > 0 ? settings_.max_steps
                                       : 30 * settings_.room_size * settings_.room_size;
  const int w = (settings_.room_size - 1) * 3 + 1,
            h = (settings_.room_size - 1) * settings_.num_rows + 1;
  spec_.name = n;
  spec_.obs_dim = kMgObsSize + 1;
  spec_.goal_dim = 2;
  spec_.act_dim = 1;
  spec_.num_actions = kMgNumActions;
  for (int k = 0; k < kMgObsSize; ++k) {
    // type 0..10, colour 0..5, state 0..2 each mapped to [-1, 1]
    const double hi = k % 3 == 0 ? 10 : k % 3 == 1 ? 5 : 2;
    spec_.obs_offset.push_back(0.5 * hi);
    spec_.obs_scale.push_back(0.5 * hi);
  }
  spec_.obs_offset.push_back(1.5);  // direction 0..3
  spec_.obs_scale.push_back(1.5);
  spec_.goal_low = {0, 0};
  spec_.goal_high = {w - 1.0, h - 1.0};
  spec_.max_episode_steps = max_steps_;
  spec_.success_threshold = 0.5;
  spec_.sparse_reward = true;
  spec_.task_reward = true;
  std::ostringstream p;
  p << n << ": MiniGrid KeyCorridor (room_size " << settings_.room_size << ", num_rows "
    << settings_.num_rows << ", " << w << "x" << h << " grid) generated per episode from the env's "
    << "stream; pick up the ball behind the locked door, reward 1 - 0.9 t/" << max_steps_
    << " on the pickup; 7 actions; obs the 7x7x3 egocentric encoding + direction; goal the "
    << "agent's cell (x, y), desired the ball's cell, goal reward 0 on it else -1; " << max_steps_
    << " steps";
  spec_.protocol = p.str();
}

GoalObs KeyCorridorEnv::reset(uint64_t seed, ResetMode mode) {
  rng_ = Rng(seed);
  return reset(mode);
}

GoalObs KeyCorridorEnv::reset(ResetMode) { return start_episode(); }

GoalObs KeyCorridorEnv::start_episode() {
  level_ = generate_key_corridor(settings_, rng_);
  world_ = level_.world;
  world_.step_count = 0;
  world_.carrying = MgCell{};
  started_ = true;
  done_ = false;
  return observe();
}

GoalObs KeyCorridorEnv::observe() const {
  GoalObs o;
  uint8_t view[kMgObsSize];
  world_.observe(view);
  o.observation.assign(view, view + kMgObsSize);
  o.observation.push_back(world_.dir);
  o.achieved_goal = {static_cast<double>(world_.agent_x), static_cast<double>(world_.agent_y)};
  o.desired_goal = {static_cast<double>(level_.ball[0]), static_cast<double>(level_.ball[1])};
  return o;
}

StepResult KeyCorridorEnv::step(const Vec& action) {
  const std::string& n = settings_.name;
  if (!started_) throw Error(n + ": step() before reset() (call reset first)");
  if (done_) throw Error(n + ": step() after the episode ended (call reset)");
  const int a = discrete_action(spec_, action);
  const MgStepEvents ev = world_.step(a);
  StepResult r;
  // KeyCorridorEnv.step: the pickup of its object (the one ball) ends the episode
  if (ev.picked_up && world_.carrying.type == kMgBall &&
      world_.carrying.color == level_.ball_color) {
    r.reward = 1.0 - 0.9 * static_cast<double>(world_.step_count) / max_steps_;
    r.terminated = true;
  }
  r.truncated = world_.step_count >= max_steps_;
  done_ = r.terminated || r.truncated;
  r.obs = observe();
  r.info.is_success = r.terminated;
  const double dx = r.obs.achieved_goal[0] - r.obs.desired_goal[0];
  const double dy = r.obs.achieved_goal[1] - r.obs.desired_goal[1];
  r.info.distance = std::sqrt(dx * dx + dy * dy);
  return r;
}

std::string KeyCorridorEnv::mission() const {
  return "pick up the " + mg_color_name(level_.ball_color) + " ball";
}

std::string KeyCorridorEnv::rng_state() const { return env_rng_state(rng_, 0); }

void KeyCorridorEnv::set_rng_state(const std::string& s) {
  uint64_t unused = 0;
  parse_env_rng_state(s, settings_.name, &rng_, &unused);
}

Picture KeyCorridorEnv::picture(int cell_px) const { return world_.picture(cell_px); }

}  // namespace dgrl
