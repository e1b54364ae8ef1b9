#pragma once
// VisualMazeEnv: the seed paper's visual maze worlds (its appendix C.2 and Figure 12):
// SpiralWorld, LoopWorld and the empty rooms with 4 and 8 goals, 6 x 6 grid worlds seen as
// 80 x 80 x 3 RGB full observations.
//
// Facts from the appendix: 6 x 6 grid worlds; pixel full observations of 80 x 80 x 3; a
// deterministic start in one corner of the loop; goals given in the state space, the agent
// receiving observations of goals; reward -1 every step and +5 on reaching the goal; in the 4-
// and 8-goal rooms each episode's goal is drawn from the goal set.
// Choices where the appendix and its figure (not available as data) leave a detail open:
//   - Layouts (kLayouts below, '#' wall, rows top-down): SpiralWorld is a one-cell-wide corridor
//     winding clockwise from the corner (0, 0) to a dead end at (3, 3); LoopWorld is the
//     one-cell-wide ring around a 4 x 4 block; the rooms have no inner wall.
//   - Starts: (0, 0), the outer end of the spiral and a corner of the loop; (2, 2) in the rooms.
//   - Goal sets: the spiral's three turns and its end (0, 5), (5, 5), (5, 0), (3, 3); the loop's
//     other three corners; the rooms' four corners, and for 8 goals also the edge cells
//     (0, 3), (3, 5), (5, 2), (2, 0) (the corners' pattern turned by 90 degrees about the
//     centre). Training draws the goal uniformly from the set; evaluation cycles through it
//     (episode i after a seeded reset uses goal i mod n).
//   - Actions: 4, deterministic: 0 up, 1 down, 2 left, 3 right (a wall or the border: stay).
//   - Reward: +5 on the step that reaches the goal (the episode terminates), -1 on every other
//     step; 100 steps (truncated; the longest shortest path is the spiral's 22).
//   - Pixels: a 1-pixel border, then 6 x 6 cells of 13 x 13 pixels (1 + 78 + 1 = 80); walls and
//     border (40, 40, 40), free cells (255, 255, 255), the agent a red (220, 30, 30) 9 x 9
//     square centred in its cell. The goal is not drawn: an observation shows the state, and a
//     goal's observation is the observation of the agent at the goal cell (goal_image()).
//
// Goal interface and the pixel observation. observation = the current 80 x 80 x 3 frame as
// 19200 values byte / 255 in [0, 1] (row-major HWC, rows top-down, RGB: ImageObsEnv's layout),
// obs_offset / obs_scale 0.5 so the normalised pixels lie in [-1, 1]; achieved_goal = the
// agent's cell (row, col), desired_goal = the goal cell. Goals stay cells rather than images so
// that goal distances and relabelled rewards are exact; the frame of any cell, the goal's
// included, is image_of(cell) (goal_image() for the desired goal), which a pixel agent reads to
// turn a relabelled goal into its observation. compute_reward is the task's reward (+5 on the
// goal cell, -1 elsewhere), so StepResult::reward equals it (EnvSpec::task_reward false).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/rng.h"
#include "envs/grid_picture.h"

namespace dgrl {

struct VisualMazeLayout {
  std::string name;                 // registry name
  std::array<const char*, 6> rows;  // '#' wall, '.' free
  std::array<int, 2> start{{0, 0}};
  std::vector<std::array<int, 2>> goals;
};

class VisualMazeEnv : public GoalEnv, public GridPictureEnv {
 public:
  static constexpr int kSize = 6;     // cells per side
  static constexpr int kCellPx = 13;  // pixels per cell in the observation
  static constexpr int kBorderPx = 1;
  static constexpr int kImagePx = 2 * kBorderPx + kSize * kCellPx;  // 80
  static constexpr int kObsDim = kImagePx * kImagePx * 3;           // 19200
  static constexpr int kNumActions = 4;
  static constexpr int kMaxSteps = 100;
  static constexpr double kStepReward = -1.0;
  static constexpr double kGoalReward = 5.0;

  // The four worlds: visual-spiral, visual-loop, visual-4goal, visual-8goal.
  static const std::vector<VisualMazeLayout>& layouts();
  static const VisualMazeLayout& layout(const std::string& name);  // throws for an unknown name

  // Throws dgrl::Error naming the layout when it is malformed (size, start or goal on a wall,
  // a goal unreachable from the start).
  explicit VisualMazeEnv(VisualMazeLayout layout);

  const EnvSpec& spec() const override { return spec_; }
  // Reseeds the stream and restarts the evaluation goal cycle.
  GoalObs reset(uint64_t seed, ResetMode mode) override;
  GoalObs reset(ResetMode mode) override;
  StepResult step(const Vec& action) override;
  // +5 where achieved and desired are the same cell (within 0.5), -1 otherwise.
  void compute_reward(const double* achieved, const double* desired, int n,
                      double* out) const override;
  std::string rng_state() const override;
  void set_rng_state(const std::string& s) override;
  // For people: the observation's drawing at cell_px per cell, with the goal cell outlined green.
  Picture picture(int cell_px) const override;

  bool is_wall(int row, int col) const;
  // The observation frame (kImagePx^2 * 3 bytes) with the agent at `cell`.
  std::vector<uint8_t> image_of(std::array<int, 2> cell) const;
  const std::vector<uint8_t>& image() const { return image_; }
  std::vector<uint8_t> goal_image() const { return image_of(goal_); }
  std::array<int, 2> cell() const { return pos_; }
  std::array<int, 2> goal() const { return goal_; }
  const VisualMazeLayout& maze_layout() const { return layout_; }
  // Shortest number of steps between two free cells (BFS), -1 if unreachable.
  int distance(std::array<int, 2> from, std::array<int, 2> to) const;

 private:
  GoalObs observe() const;
  GoalObs start_episode(ResetMode mode);

  VisualMazeLayout layout_;
  EnvSpec spec_;
  Rng rng_;
  uint64_t eval_episodes_ = 0;
  std::array<int, 2> pos_{{0, 0}}, goal_{{0, 0}};
  std::vector<uint8_t> image_;
  int steps_ = 0;
  bool started_ = false;
  bool done_ = false;
};

}  // namespace dgrl
