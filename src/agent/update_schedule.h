#pragma once
// When the learners update during training, how often, and the guard on what they return:
//   train.update_schedule=step     updates_per_step low-level updates after every env step (the
//                                  fraction carried to the next step), then the high level's
//                                  update at that step (HRAC: hrac.updates_per_proposal every
//                                  hrac.k steps)
//   train.update_schedule=episode  HRAC's train.py: at each episode's end, the controller as
//                                  many times as the episode had steps, then the high level's
//                                  update for the episode (HRAC: ceil(steps / k) proposals' worth);
//                                  an on-policy controller (A2C, HRAC's discrete agent) once, on
//                                  the episode itself
// and, between episodes, the high level's own periodic work (HRAC: the adjacency network when it
// is due). The high level is reached only through HighLevel::update; what it does at each point
// is its own (agent/high_level.h). Nothing updates before train.warmup_steps. A non-finite loss
// throws NonFinite.
#include "agent/high_level.h"
#include "agent/settings.h"
#include "agent/train_state.h"
#include "core/rng.h"
#include "learning/low_level.h"
#include "learning/replay_buffer.h"

namespace dgrl {

class UpdateSchedule {
 public:
  // Every argument must outlive the schedule. The losses go to s.last_update / s.last_manager,
  // the time to s.time.update. hl is the training high level of the moment (the trainer builds
  // a new one after a graph rebuild or a rollback).
  UpdateSchedule(const RunConfig& cfg, ReplayBuffer& replay, LowLevelAgent& agent, Rng& rng,
                 TrainState& s);
  void after_step(HighLevel& hl);                // s.step was just counted
  void after_episode(int steps, HighLevel& hl);  // the episode is in replay
  void between_episodes(HighLevel& hl);

 private:
  void update_low(double n);
  void update_on_policy();
  // the high level's update at this point: its stats into s.last_manager, a NaN thrown
  HighLevelUpdate update_high(HighLevel& hl, const UpdateTick& tick);

  const RunConfig& cfg_;
  ReplayBuffer& replay_;
  LowLevelAgent& agent_;
  Rng& rng_;
  TrainState& s_;
  Batch batch_;
};

}  // namespace dgrl
