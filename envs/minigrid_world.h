#pragma once
// MiniGridWorld: the grid, objects, agent and dynamics of Farama-Foundation/Minigrid
// (minigrid/minigrid_env.py MiniGridEnv.step and gen_obs, minigrid/core/grid.py,
// minigrid/core/world_object.py, minigrid/core/constants.py), in C++ with no Python at run
// time. Generators (envs/key_corridor.h) fill it; a GoalEnv wraps it.
//
// As in MiniGrid: x is the column (0 at the left), y the row (0 at the top); directions 0 right
// (+x), 1 down (+y), 2 left, 3 up; cells hold at most one object, encoded (type, colour, state)
// with MiniGrid's OBJECT_TO_IDX, COLOR_TO_IDX and door states 0 open, 1 closed, 2 locked.
// The agent is not a cell object (agent_x/agent_y/dir).
//
// Dynamics (MiniGridEnv.step): left/right turn; forward moves onto an empty cell or an
// overlappable object (open door, floor, goal, lava; goal and lava end the episode, the goal with
// the time-discounted reward); pickup takes a key, ball or box in front when carrying nothing;
// drop puts the carried object on an empty cell in front; toggle opens or closes an unlocked
// door, unlocks and opens a locked door when carrying a key of its colour, and replaces a box by
// its (here always empty) contents; done does nothing. Every action counts one step.
//
// Observation (MiniGridEnv.gen_obs, agent_view_size 7, see_through_walls False): the 7 x 7 view
// in front of the agent (the agent at view (3, 6), facing view "up"), cells outside the grid
// read as walls, occlusion by MiniGrid's process_vis (walls and closed doors hide what is
// behind them; hidden cells encode as unseen (0, 0, 0)), and the agent's own cell shows what it
// carries (else empty). Written as numpy's image[i][j][c] in C order: index (i * 7 + j) * 3 + c
// with i the view's column and j its row.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "envs/grid_picture.h"

namespace dgrl {

// MiniGrid's OBJECT_TO_IDX.
enum MgType : uint8_t {
  kMgUnseen = 0,
  kMgEmpty = 1,
  kMgWall = 2,
  kMgFloor = 3,
  kMgDoor = 4,
  kMgKey = 5,
  kMgBall = 6,
  kMgBox = 7,
  kMgGoal = 8,
  kMgLava = 9,
  kMgAgent = 10,
};
// MiniGrid's COLOR_TO_IDX.
enum MgColor : uint8_t {
  kMgRed = 0,
  kMgGreen = 1,
  kMgBlue = 2,
  kMgPurple = 3,
  kMgYellow = 4,
  kMgGrey = 5
};
// Door states (MiniGrid's STATE_TO_IDX).
enum MgDoor : uint8_t { kMgOpen = 0, kMgClosed = 1, kMgLocked = 2 };
// MiniGrid's Actions.
enum MgAction : int {
  kMgLeft = 0,
  kMgRight = 1,
  kMgForward = 2,
  kMgPickup = 3,
  kMgDrop = 4,
  kMgToggle = 5,
  kMgDone = 6,
};
inline constexpr int kMgNumActions = 7;
inline constexpr int kMgView = 7;                                           // agent_view_size
inline constexpr int kMgObsSize = kMgView * kMgView * 3;                    // 147
inline constexpr int kMgDirVec[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};  // DIR_TO_VEC
// MiniGrid's COLOR_NAMES, sorted by name as MiniGrid sorts them: _rand_color draws from this.
inline constexpr std::array<MgColor, 6> kMgColorNames{
    {kMgBlue, kMgGreen, kMgGrey, kMgPurple, kMgRed, kMgYellow}};
std::string mg_color_name(uint8_t color);
std::string mg_type_name(uint8_t type);

struct MgCell {
  uint8_t type = kMgEmpty;
  uint8_t color = 0;
  uint8_t state = 0;  // doors only
  bool operator==(const MgCell& o) const {
    return type == o.type && color == o.color && state == o.state;
  }
  bool operator!=(const MgCell& o) const { return !(*this == o); }
};
inline constexpr MgCell kMgWallCell{kMgWall, kMgGrey, 0};

// What one step did, for the task on top (KeyCorridor rewards the pickup of its object).
struct MgStepEvents {
  bool picked_up = false;  // pickup took an object (now carrying)
  bool reached_goal = false;
  bool entered_lava = false;
};

struct MiniGridWorld {
  int width = 0, height = 0;
  std::vector<MgCell> cells;  // row-major, y * width + x
  int agent_x = -1, agent_y = -1, dir = 0;
  MgCell carrying{kMgEmpty, 0, 0};  // type kMgEmpty: nothing
  int step_count = 0;

  MiniGridWorld() = default;
  MiniGridWorld(int w, int h) : width(w), height(h), cells(static_cast<size_t>(w) * h) {}
  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  const MgCell& at(int x, int y) const { return cells[static_cast<size_t>(y) * width + x]; }
  MgCell& at(int x, int y) { return cells[static_cast<size_t>(y) * width + x]; }
  bool empty(int x, int y) const { return at(x, y).type == kMgEmpty; }
  void wall_rect(int x, int y, int w, int h);
  std::array<int, 2> front() const {
    return {{agent_x + kMgDirVec[dir][0], agent_y + kMgDirVec[dir][1]}};
  }
  // One action (0..6); step_count grows by one. Throws dgrl::Error for an unknown action.
  MgStepEvents step(int action);
  // The 147-value egocentric encoding (see the header comment) into out[0..147).
  void observe(uint8_t* out) const;
  // MiniGrid's get_view_coords: world (x, y) in the agent's view, possibly outside 0..6.
  std::array<int, 2> view_coords(int x, int y) const;
  // A top-down picture after MiniGrid's tile drawing (simplified shapes, MiniGrid's colours).
  Picture picture(int cell_px) const;
};

bool mg_can_overlap(const MgCell& c);
bool mg_can_pickup(const MgCell& c);
// Can the agent see past this cell (walls and closed or locked doors block the view)?
bool mg_see_behind(const MgCell& c);
Rgb mg_rgb(uint8_t color);

}  // namespace dgrl
