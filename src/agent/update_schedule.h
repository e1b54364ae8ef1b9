#pragma once
// When the learners update during training, how often, and the guard on what they return:
//   train.update_schedule=step     updates_per_step low-level updates after every env step (the
//                                  fraction carried to the next step), the manager's
//                                  hrac.updates_per_proposal every hrac.k steps
//   train.update_schedule=episode  HRAC's train.py: at each episode's end, the controller as
//                                  many times as the episode had steps, the manager
//                                  ceil(steps / k) proposals' worth
// and, between episodes, the manager's adjacency network when it is due. Nothing updates before
// train.warmup_steps. A non-finite loss throws NonFinite.
#include "agent/settings.h"
#include "agent/train_state.h"
#include "core/rng.h"
#include "learning/hrac.h"
#include "learning/low_level.h"
#include "learning/replay_buffer.h"

namespace dgrl {

class UpdateSchedule {
 public:
  // Every argument must outlive the schedule; manager is null without a learned high level.
  // The losses go to s.last_update / s.last_manager, the time to s.time.update.
  UpdateSchedule(const RunConfig& cfg, ReplayBuffer& replay, LowLevelAgent& agent,
                 HRACManager* manager, Rng& rng, TrainState& s);
  void after_step();              // s.step was just counted
  void after_episode(int steps);  // the episode is in replay
  void between_episodes();

 private:
  void update_low(double n);
  void update_manager(int n);

  const RunConfig& cfg_;
  ReplayBuffer& replay_;
  LowLevelAgent& agent_;
  HRACManager* manager_;
  Rng& rng_;
  TrainState& s_;
  Batch batch_;
};

}  // namespace dgrl
