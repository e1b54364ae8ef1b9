#include "agent/update_schedule.h"

#include <chrono>
#include <string>

namespace dgrl {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

UpdateSchedule::UpdateSchedule(const RunConfig& cfg, ReplayBuffer& replay, LowLevelAgent& agent,
                               HRACManager* manager, Rng& rng, TrainState& s)
    : cfg_(cfg), replay_(replay), agent_(agent), manager_(manager), rng_(rng), s_(s) {}

void UpdateSchedule::after_step() {
  if (cfg_.train.update_schedule == "episode" || s_.step < cfg_.train.warmup_steps ||
      replay_.transitions() == 0)
    return;
  auto tu = Clock::now();
  update_low(cfg_.train.updates_per_step);
  if (manager_ && s_.step % cfg_.hrac.k == 0) update_manager(cfg_.hrac.updates_per_proposal);
  s_.time.update += since(tu);
}

void UpdateSchedule::after_episode(int steps) {
  if (cfg_.train.update_schedule != "episode" || s_.step < cfg_.train.warmup_steps) return;
  auto tu = Clock::now();
  update_low(cfg_.train.updates_per_step * steps);
  if (manager_)
    update_manager(((steps + cfg_.hrac.k - 1) / cfg_.hrac.k) * cfg_.hrac.updates_per_proposal);
  s_.time.update += since(tu);
}

void UpdateSchedule::between_episodes() {
  if (!manager_ || !manager_->adjacency_due()) return;
  auto ta = Clock::now();
  ManagerStats as = manager_->train_adjacency(rng_);
  if (!as.nonfinite.empty()) throw NonFinite{as.nonfinite, s_.step};
  s_.last_manager.adjacency_loss = as.adjacency_loss;
  s_.time.update += since(ta);
}

// n low-level updates, in whole updates: the fraction is carried to the next call
void UpdateSchedule::update_low(double n) {
  s_.update_credit += n;
  while (s_.update_credit >= 1.0) {
    replay_.sample(cfg_.low.td3.batch_size, rng_, &batch_);
    if (agent_.wants_candidates()) replay_.sample_candidates(rng_, &batch_);
    s_.last_update = agent_.update(batch_, rng_);
    if (!s_.last_update.nonfinite.empty())
      throw NonFinite{
          s_.last_update.nonfinite + " in low-level update " + std::to_string(agent_.updates() + 1),
          s_.step};
    s_.update_credit -= 1.0;
  }
}

void UpdateSchedule::update_manager(int n) {
  for (int u = 0; u < n; ++u) {
    const ManagerStats ms = manager_->update(agent_, rng_);
    if (!ms.nonfinite.empty())
      throw NonFinite{
          ms.nonfinite + " in manager update " + std::to_string(manager_->updates() + 1), s_.step};
    s_.last_manager = ms;
  }
}

}  // namespace dgrl
