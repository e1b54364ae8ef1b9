#pragma once
// KeyChestEnv: HRAC's discrete key-and-chest task (trzhang0116/HRAC discrete/env.py, class
// KeyChestEnv, with the arguments discrete/agent.py builds it with), the seed paper's
// discrete prototype task (its appendix C.3 and Figure 7).
//
// Facts from HRAC's code:
//   layout: the 13 x 17 text grid of discrete/env.py, rows top-down, 'w' wall (kLayout below):
//     outer walls; row 3 and row 9 walls at columns 0-13 with a two-cell gap at columns 14-15;
//     row 6 walls at columns 3-13, open at column 2 and at columns 14-15 (the key K sits at
//     column 1 of that row). Chest B (2, 1), key K (6, 1), start S (11, 7), as (row, col).
//   actions: 4, HRAC's acts list: 0 up (-1, 0), 1 down (+1, 0), 2 left (0, -1), 3 right (0, +1).
//   noise: with probability random_action_prob (0.25) the action is redrawn uniformly from all 4
//     (rng.rand() < p, then rng.randint(4)), so the chosen action itself may come back: the
//     executed action differs from the chosen one with probability 0.25 * 3 / 4 = 0.1875.
//   moves: into a wall the agent stays put; the step still counts.
//   reward: +1 on the step that first enters the key cell (has_key 0 -> 1), +5 on a step that
//     enters the chest cell while holding the key (the episode ends: terminated); 0 otherwise.
//     Entering the chest without the key gives 0 and does not end the episode.
//   time limit: step_limit 500 (truncated at step 500).
//   start: agent.py builds both its training and its evaluation env with random_start=True: a
//     start uniform over the free cells in row-major order except the last one
//     (start_states[rng.randint(n_states - 1)], numpy's exclusive bound), so (11, 15) is never a
//     start while the key and chest cells can be. With random_start=False (this env's
//     "fixed-start" protocol) the start is S = (11, 7). has_key is 0 at every reset, also when
//     the episode starts on the key cell (the key is then taken by stepping off and back).
// Where this env chooses:
//   - Seeding: HRAC draws everything from one np.random.RandomState(seed), never reseeded; here
//     one Rng: reset(seed) reseeds it, reset(mode) continues it. The draws are not numpy's.
//   - The training and evaluation modes are the same distribution (HRAC's two envs differ only
//     in their seed).
//
// Goal interface. HRAC's manager proposes subgoals in the state space, so the goal space is the
// state: achieved_goal = observation = (row, col, has_key); desired_goal = the chest with the key
// (2, 1, 1), reached exactly when the task succeeds. compute_reward is the low level's
// goal-reaching reward of the seed's C.3: sparse, 0 within Euclidean distance 0.5 of the goal
// (that is, the same state), -1 otherwise. StepResult::reward is the task's reward above
// (EnvSpec::task_reward): the high level learns from it. info.is_success = the chest opened.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/rng.h"
#include "envs/grid_picture.h"

namespace dgrl {

struct KeyChestSettings {
  int step_limit = 500;              // HRAC KeyChestEnv(step_limit=500)
  double random_action_prob = 0.25;  // HRAC's default
  bool random_start = true;          // HRAC agent.py: random_start=True (false: start at S)
  std::string name = "keychest";     // EnvSpec::name
};

class KeyChestEnv : public GoalEnv, public GridPictureEnv {
 public:
  static constexpr int kRows = 13;
  static constexpr int kCols = 17;
  static constexpr int kNumActions = 4;
  static const std::array<const char*, kRows> kLayout;  // HRAC's text, 'w' wall
  static constexpr std::array<int, 2> kStart{{11, 7}};
  static constexpr std::array<int, 2> kKey{{6, 1}};
  static constexpr std::array<int, 2> kChest{{2, 1}};
  static constexpr double kKeyReward = 1.0;
  static constexpr double kChestReward = 5.0;

  // Throws dgrl::Error naming the setting when one is out of range.
  explicit KeyChestEnv(KeyChestSettings settings = {});

  const EnvSpec& spec() const override { return spec_; }
  GoalObs reset(uint64_t seed, ResetMode mode) override;
  GoalObs reset(ResetMode mode) override;
  // action: {index} (discrete_action). Throws dgrl::Error before a reset or after the episode
  // ended (HRAC's step returns None then).
  StepResult step(const Vec& action) override;
  std::string rng_state() const override;
  void set_rng_state(const std::string& s) override;
  Picture picture(int cell_px) const override;

  static bool is_wall(int row, int col);
  // Free cells in row-major order (HRAC's start_states).
  static std::vector<std::array<int, 2>> free_cells();
  // Places the agent between steps (tests, tools); the episode's step count is kept.
  void set_state(int row, int col, bool has_key);
  std::array<int, 2> cell() const { return pos_; }
  bool has_key() const { return has_key_; }
  int episode_steps() const { return steps_; }
  // The action step() executed last (after the random replacement), -1 before the first step.
  int last_action() const { return last_action_; }
  const KeyChestSettings& settings() const { return settings_; }

 private:
  GoalObs start_episode();
  GoalObs observe() const;

  KeyChestSettings settings_;
  EnvSpec spec_;
  Rng rng_;
  std::vector<std::array<int, 2>> free_;
  std::array<int, 2> pos_{{0, 0}};
  bool has_key_ = false;
  int steps_ = 0;
  int last_action_ = -1;
  bool started_ = false;
  bool done_ = false;
};

}  // namespace dgrl
