#pragma once
// KeyCorridorEnv: MiniGrid's KeyCorridor (Farama-Foundation/Minigrid minigrid/envs/keycorridor.py
// on minigrid/core/roomgrid.py's RoomGrid), registered as MiniGrid-KeyCorridorS4R3-v0's
// configuration: room_size 4, num_rows 3 (three columns of rooms, RoomGrid's default), so a
// 10 x 10 grid of rooms with 2 x 2 interiors; the seed paper's MiniGrid task (appendix C.4,
// after AMIGo's setup). Dynamics and observation: envs/minigrid_world.h.
//
// Generation, in MiniGrid's order of random draws (RoomGrid._gen_grid, then
// KeyCorridorEnv._gen_grid); _rand_int(lo, hi) is uniform over [lo, hi):
//   1. walls around every room; for each room (row-major) a door position on its right wall
//      (random row of the interior) and on its bottom wall (random column), where a neighbour is.
//   2. the middle column's rooms joined into a hallway (the walls between them removed).
//   3. room_idx = _rand_int(0, num_rows): a locked door of random colour on the left wall of the
//      right-column room in that row, and the ball of random colour in that room.
//   4. the key, the locked door's colour, in the left-column room of row _rand_int(0, num_rows).
//   5. the agent in the middle room (row num_rows / 2) at a random free cell with a random
//      direction, redrawn until the cell in front is empty or a wall.
//   6. RoomGrid.connect_all: until every room is reachable through doors, add a closed
//      unlocked door of random colour at a random room's random door position, never on the
//      locked room; more than 5000 tries is an error, as in MiniGrid.
//   Objects avoid occupied cells, the agent and cells within Manhattan distance 1 of the agent's
//   position at that time (RoomGrid's reject_next_to; max_tries 1000).
// Task: pick up the ball (the agent must take the key, unlock the door, put the key down and
// take the ball). Reward on that pickup 1 - 0.9 * step_count / max_steps, the episode then
// terminates; 0 otherwise; max_steps 30 * room_size^2 = 480 (truncated).
// Where this env chooses:
//   - Seeding: one Rng; reset(seed) reseeds it and generates; reset(mode) continues it (a new
//     level each episode, as a MiniGrid env reset without a seed). The draws are not numpy's, so
//     a seed gives another level than MiniGrid's seed would. Train and eval: the same
//     distribution (MiniGrid has one).
//   - Observation vector (obs_dim 148): the 147 encoded view values, then the direction
//     (MiniGrid's obs["direction"]); the mission string is mission().
//
// Goal interface. AMIGo's teacher proposes goal cells for the student, so the goal space is the
// agent's cell: achieved_goal = (x, y) of the agent, desired_goal = the ball's cell at the start
// of the episode. compute_reward is the goal-reaching reward (0 on the goal cell, else -1):
// for proposed cells the agent can stand on; the ball's own cell is never entered while the ball
// is there, so the task is scored by StepResult::reward (the task's, EnvSpec::task_reward) and
// info.is_success (the ball picked up), info.distance the Euclidean distance to the ball's cell.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/rng.h"
#include "envs/grid_picture.h"
#include "envs/minigrid_world.h"

namespace dgrl {

struct KeyCorridorSettings {
  int room_size = 4;  // S4
  int num_rows = 3;   // R3
  int max_steps = 0;  // 0: MiniGrid's 30 * room_size^2
  std::string name = "minigrid-keycorridor-s4r3";
};

// The generated level: the world at the start plus where its pieces are.
struct KeyCorridorLevel {
  MiniGridWorld world;
  int locked_row = 0;               // room row of the locked room (column 2)
  std::array<int, 2> door{{0, 0}};  // the locked door's cell
  std::array<int, 2> ball{{0, 0}};  // the object to pick up
  std::array<int, 2> key{{0, 0}};
  uint8_t door_color = 0, ball_color = 0;
  int extra_doors = 0;  // doors connect_all added
};

// MiniGrid's KeyCorridor generator on `rng` (see the header comment); throws dgrl::Error when
// rejection sampling or connect_all gives up (MiniGrid's RecursionError).
KeyCorridorLevel generate_key_corridor(const KeyCorridorSettings& s, Rng& rng);

class KeyCorridorEnv : public GoalEnv, public GridPictureEnv {
 public:
  explicit KeyCorridorEnv(KeyCorridorSettings settings = {});

  const EnvSpec& spec() const override { return spec_; }
  GoalObs reset(uint64_t seed, ResetMode mode) override;
  GoalObs reset(ResetMode mode) override;
  // action: {index 0..6} (discrete_action). Throws dgrl::Error before a reset or after the end.
  StepResult step(const Vec& action) override;
  std::string rng_state() const override;
  void set_rng_state(const std::string& s) override;
  Picture picture(int cell_px) const override;

  const MiniGridWorld& world() const { return world_; }
  const KeyCorridorLevel& level() const { return level_; }
  // "pick up the <colour> ball"
  std::string mission() const;
  int max_steps() const { return max_steps_; }

 private:
  GoalObs start_episode();
  GoalObs observe() const;

  KeyCorridorSettings settings_;
  int max_steps_ = 0;
  EnvSpec spec_;
  Rng rng_;
  KeyCorridorLevel level_;
  MiniGridWorld world_;
  bool started_ = false;
  bool done_ = false;
};

}  // namespace dgrl
