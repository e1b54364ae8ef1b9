#include "agent/update_schedule.h"

#include <chrono>
#include <string>

#include "agent/clock.h"

namespace dgrl {

UpdateSchedule::UpdateSchedule(const RunConfig& cfg, ReplayBuffer& replay, LowLevelAgent& agent,
                               Rng& rng, TrainState& s)
    : cfg_(cfg), replay_(replay), agent_(agent), rng_(rng), s_(s) {}

void UpdateSchedule::after_step(HighLevel& hl) {
  if (cfg_.train.update_schedule == UpdateScheduleKind::kEpisode ||
      s_.step < cfg_.train.warmup_steps || replay_.transitions() == 0)
    return;
  auto tu = Clock::now();
  update_low(cfg_.train.updates_per_step);
  UpdateTick tick;
  tick.point = UpdateTick::kStep;
  tick.step = s_.step;
  update_high(hl, tick);
  s_.time.update += since(tu);
}

void UpdateSchedule::after_episode(int steps, HighLevel& hl) {
  if (cfg_.train.update_schedule != UpdateScheduleKind::kEpisode ||
      s_.step < cfg_.train.warmup_steps)
    return;
  auto tu = Clock::now();
  if (agent_.on_policy())
    update_on_policy();
  else
    update_low(cfg_.train.updates_per_step * steps);
  UpdateTick tick;
  tick.point = UpdateTick::kEpisodeEnd;
  tick.step = s_.step;
  tick.episode_steps = steps;
  update_high(hl, tick);
  s_.time.update += since(tu);
}

void UpdateSchedule::between_episodes(HighLevel& hl) {
  auto ta = Clock::now();
  UpdateTick tick;
  tick.point = UpdateTick::kBetweenEpisodes;
  tick.step = s_.step;
  // only periodic work done counts as update time (a learned high level's adjacency training)
  if (update_high(hl, tick).adjacency) s_.time.update += since(ta);
}

// n low-level updates, in whole updates: the fraction is carried to the next call
void UpdateSchedule::update_low(double n) {
  s_.update_credit += n;
  while (s_.update_credit >= 1.0) {
    replay_.sample(cfg_.low.actor_critic.batch_size, rng_, &batch_);
    if (agent_.wants_candidates()) replay_.sample_candidates(rng_, &batch_);
    s_.last_update = agent_.update(batch_, rng_);
    if (!s_.last_update.nonfinite.empty())
      throw NonFinite{
          s_.last_update.nonfinite + " in low-level update " + std::to_string(agent_.updates() + 1),
          s_.step};
    s_.update_credit -= 1.0;
  }
}

// an on-policy learner's one update on the episode just stored
void UpdateSchedule::update_on_policy() {
  replay_.newest_episode(&batch_);
  s_.last_update = agent_.update(batch_, rng_);
  if (!s_.last_update.nonfinite.empty())
    throw NonFinite{
        s_.last_update.nonfinite + " in low-level update " + std::to_string(agent_.updates() + 1),
        s_.step};
}

HighLevelUpdate UpdateSchedule::update_high(HighLevel& hl, const UpdateTick& tick) {
  HighLevelUpdate u = hl.update(tick, rng_);
  // the finite updates before a NaN count, as each did when it returned
  if (u.updates > 0) s_.last_manager = u.stats;
  if (!u.nonfinite.empty()) throw NonFinite{u.nonfinite, s_.step};
  if (u.adjacency) s_.last_manager.adjacency_loss = u.stats.adjacency_loss;
  return u;
}

}  // namespace dgrl
