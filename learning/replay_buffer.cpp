#include "learning/replay_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/error.h"

namespace dgrl {

HerStrategy parse_her_strategy(const std::string& s) {
  return parse_enum(her_strategy_names(), "replay.her_strategy", s);
}

ReplayBuffer::ReplayBuffer(const EnvSpec& spec, const ReplaySettings& settings)
    : spec_(spec), settings_(settings), strategy_(settings.her_strategy) {
  T_ = spec.max_episode_steps;
  if (T_ <= 0) throw Error("replay: env spec has no time limit (max_episode_steps <= 0)");
  slots_ = std::max<long long>(1, settings.capacity / T_);
  size_t rows = static_cast<size_t>(slots_) * (T_ + 1);
  (spec.obs_bytes ? obs8_.assign(rows * spec.obs_dim, 0) : obs_.assign(rows * spec.obs_dim, 0.0));
  ag_.assign(rows * spec.goal_dim, 0.0);
  act_.assign(static_cast<size_t>(slots_) * T_ * spec.act_dim, 0.0);
  goals_per_slot_ = settings.goal_source == GoalSource::kSubgoal ? T_ : 1;
  // A held-out goal drawn by relabelling falls back to the transition's own goal, which must
  // then be one the env drew for training; a manager's subgoal may lie anywhere.
  if (!spec.held_out_goals.empty() && goals_per_slot_ > 1)
    throw Error("replay: " + spec.name +
                " holds goals out of training (its protocol), which replay.goal_source "
                "subgoal cannot honour; use replay.goal_source episode or another protocol");
  dg_.assign(static_cast<size_t>(slots_) * goals_per_slot_ * spec.goal_dim, 0.0);
  lengths_.assign(slots_, 0);
}

void ReplayBuffer::keep_goal_observations() {
  const std::string who = "replay: goal observations of " + spec_.name;
  if (!spec_.goal_observation) throw Error(who + ": the env cannot show its goals as observations");
  if (!spec_.obs_bytes) throw Error(who + ": only byte (pixel) observations are kept this way");
  if (goals_per_slot_ != 1)
    throw Error(who + ": replay.goal_source subgoal keeps a goal per step; set it to episode");
  if (added_ > 0) throw Error(who + ": asked for after episodes were added");
  goal_obs_ = true;
  dg_obs8_.assign(static_cast<size_t>(slots_) * spec_.obs_dim, 0);
}

void ReplayBuffer::add(const EpisodeRecord& ep) {
  const int T = ep.steps;
  if (T <= 0 || T > T_) throw Error("replay: episode of " + std::to_string(T) + " steps");
  const int od = spec_.obs_dim, gd = spec_.goal_dim, ad = spec_.act_dim;
  long long slot = added_ % slots_;
  if (added_ >= slots_) transitions_ -= lengths_[slot];
  size_t row = static_cast<size_t>(slot) * (T_ + 1);
  if (spec_.obs_bytes) {
    const size_t n = static_cast<size_t>(T + 1) * od;
    for (size_t k = 0; k < n; ++k) {
      // the env declares bytes; a value that is not one is a bug to report, not to round away
      const double b = std::round(ep.obs[k] * 255.0);
      if (!(b >= 0 && b <= 255) || std::abs(ep.obs[k] * 255.0 - b) > 1e-6)
        throw Error("replay: " + spec_.name + " declares byte observations (obs_bytes) but gave " +
                    std::to_string(ep.obs[k]) + ", not a byte / 255");
      obs8_[row * od + k] = static_cast<uint8_t>(b);
    }
  } else {
    std::memcpy(&obs_[row * od], ep.obs.data(), sizeof(double) * (T + 1) * od);
  }
  std::memcpy(&ag_[row * gd], ep.achieved.data(), sizeof(double) * (T + 1) * gd);
  std::memcpy(&act_[static_cast<size_t>(slot) * T_ * ad], ep.actions.data(),
              sizeof(double) * T * ad);
  double* dg = &dg_[static_cast<size_t>(slot) * goals_per_slot_ * gd];
  if (goals_per_slot_ == 1) {
    std::memcpy(dg, ep.desired.data(), sizeof(double) * gd);
    if (goal_obs_) {
      std::vector<double> frame(od);
      spec_.goal_observation(ep.desired.data(), frame.data());
      uint8_t* out = &dg_obs8_[static_cast<size_t>(slot) * od];
      for (int k = 0; k < od; ++k)
        out[k] = static_cast<uint8_t>(std::lround(std::clamp(frame[k], 0.0, 1.0) * 255.0));
    }
  } else {
    if (ep.step_goals.size() != static_cast<size_t>(T) * gd)
      throw Error("replay: replay.goal_source=subgoal needs one subgoal per step (got " +
                  std::to_string(ep.step_goals.size() / std::max(gd, 1)) + " for " +
                  std::to_string(T) + " steps)");
    std::memcpy(dg, ep.step_goals.data(), sizeof(double) * T * gd);
  }
  lengths_[slot] = T;
  transitions_ += T;
  ++added_;
}

const double* ReplayBuffer::episode_achieved(int i) const {
  return &ag_[static_cast<size_t>(i) * (T_ + 1) * spec_.goal_dim];
}

void ReplayBuffer::obs_row(size_t row, float* out) const {
  const int od = spec_.obs_dim;
  if (spec_.obs_bytes) {
    const uint8_t* o = &obs8_[row * od];
    for (int k = 0; k < od; ++k) out[k] = static_cast<float>(o[k] / 255.0);
  } else {
    const double* o = &obs_[row * od];
    for (int k = 0; k < od; ++k) out[k] = static_cast<float>(o[k]);
  }
}

void ReplayBuffer::copy_obs(int i, int t, float* out) const {
  obs_row(static_cast<size_t>(i) * (T_ + 1) + t, out);
}

void ReplayBuffer::sample(int n, Rng& rng, Batch* out) const {
  if (transitions_ == 0) throw Error("replay: sample from an empty buffer");
  const int gd = spec_.goal_dim;
  size_batch(n, out);
  for (int i = 0; i < n; ++i) {
    const auto [slot, t] = random_transition(rng);
    const int len = lengths_[slot];
    size_t row = static_cast<size_t>(slot) * (T_ + 1);
    const double* ag = &ag_[row * gd];
    // goal: the episode's own (or this step's subgoal), or an achieved goal of the same episode
    // (HER)
    const double* g =
        &dg_[(static_cast<size_t>(slot) * goals_per_slot_ + (goals_per_slot_ > 1 ? t : 0)) * gd];
    // One draw splits the goals: HER (her_ratio), a random buffer state (her_random_ratio), the
    // rest keep their own. Without her_random_ratio the draws are what they always were.
    const bool draw = strategy_ != HerStrategy::kNone || settings_.her_random_ratio > 0;
    const double u = draw ? rng.uniform() : 1.0;
    long long goal_row = -1;  // the flat row that achieved g, for goal observations
    if (strategy_ != HerStrategy::kNone && u < settings_.her_ratio) {
      int tg = len;
      if (strategy_ == HerStrategy::kFuture) {
        const int reach = settings_.her_future_steps > 0
                              ? std::min(len - t, settings_.her_future_steps)
                              : len - t;
        tg = t + 1 + static_cast<int>(rng.index(reach));
      } else if (strategy_ == HerStrategy::kEpisode) {
        tg = static_cast<int>(rng.index(len + 1));
      }
      g = ag + static_cast<size_t>(tg) * gd;
      goal_row = static_cast<long long>(row) + tg;
    } else if (settings_.her_random_ratio > 0 &&
               u < (strategy_ != HerStrategy::kNone ? settings_.her_ratio : 0.0) +
                       settings_.her_random_ratio) {
      // RIS's HER.py sample_replay_buffer_states_as_goals: the achieved goal after a uniformly
      // drawn transition of the whole buffer
      const auto [gs, gt] = random_transition(rng);
      goal_row = gs * (T_ + 1) + gt + 1;
      g = &ag_[static_cast<size_t>(goal_row) * gd];
    }
    // a goal the env holds out of training is never trained on: the episode's own goal instead
    if (goal_row >= 0 && is_held_out(spec_, g)) {
      g = &dg_[static_cast<size_t>(slot) * gd];
      goal_row = -1;
    }
    fill_row(i, slot, t, g, out, goal_row);
  }
}

void ReplayBuffer::newest_episode(Batch* out) const {
  if (added_ == 0) throw Error("replay: no episode stored yet");
  const long long slot = (added_ - 1) % slots_;
  const int len = lengths_[slot], gd = spec_.goal_dim;
  size_batch(len, out);
  for (int t = 0; t < len; ++t)
    fill_row(
        t, slot, t,
        &dg_[(static_cast<size_t>(slot) * goals_per_slot_ + (goals_per_slot_ > 1 ? t : 0)) * gd],
        out);
}

void ReplayBuffer::size_batch(int n, Batch* out) const {
  const size_t od = spec_.obs_dim, gd = spec_.goal_dim, ad = spec_.act_dim;
  out->n = n;
  out->obs.resize(n * od);
  out->next_obs.resize(n * od);
  out->goal.resize(n * gd);
  out->action.resize(n * ad);
  out->reward.resize(n);
  if (goal_obs_) out->goal_obs.resize(n * od);
}

void ReplayBuffer::fill_row(int i, long long slot, int t, const double* g, Batch* out,
                            long long goal_row) const {
  const int od = spec_.obs_dim, gd = spec_.goal_dim, ad = spec_.act_dim;
  const size_t row = static_cast<size_t>(slot) * (T_ + 1);
  obs_row(row + t, &out->obs[static_cast<size_t>(i) * od]);
  obs_row(row + t + 1, &out->next_obs[static_cast<size_t>(i) * od]);
  for (int k = 0; k < gd; ++k) out->goal[i * gd + k] = static_cast<float>(g[k]);
  const double* a = &act_[(static_cast<size_t>(slot) * T_ + t) * ad];
  for (int k = 0; k < ad; ++k) out->action[i * ad + k] = static_cast<float>(a[k]);
  if (goal_obs_) {
    float* go = &out->goal_obs[static_cast<size_t>(i) * od];
    if (goal_row >= 0) {
      obs_row(static_cast<size_t>(goal_row), go);
    } else {
      const uint8_t* o = &dg_obs8_[static_cast<size_t>(slot) * od];
      for (int k = 0; k < od; ++k) go[k] = static_cast<float>(o[k] / 255.0);
    }
  }
  out->reward[i] = static_cast<float>(goal_reward(
      spec_, &ag_[(row + t + 1) * gd], g, settings_.reach_dims, settings_.reach_per_component));
}

std::pair<long long, int> ReplayBuffer::random_transition(Rng& rng) const {
  // uniform over transitions: uniform slot and step, rejecting steps past the episode's end
  const long long stored = num_episodes();
  long long slot;
  int t;
  do {
    slot = static_cast<long long>(rng.index(stored));
    t = static_cast<int>(rng.index(T_));
  } while (t >= lengths_[slot]);
  return {slot, t};
}

size_t ReplayBuffer::random_row(Rng& rng) const {
  // uniform over stored rows (steps + 1 per episode): uniform slot and row, rejecting rows past
  // the episode's end
  const long long stored = num_episodes();
  long long slot;
  int t;
  do {
    slot = static_cast<long long>(rng.index(stored));
    t = static_cast<int>(rng.index(T_ + 1));
  } while (t > lengths_[slot]);
  return static_cast<size_t>(slot) * (T_ + 1) + t;
}

void ReplayBuffer::sample_candidates(Rng& rng, Batch* out) const {
  if (transitions_ == 0) throw Error("replay: sample from an empty buffer");
  const int od = spec_.obs_dim, gd = spec_.goal_dim, n = out->n;
  out->cand_obs.resize(static_cast<size_t>(n) * od);
  out->cand_goal.resize(static_cast<size_t>(n) * gd);
  for (int i = 0; i < n; ++i) {
    size_t row = random_row(rng);
    // subgoals are goals the policy is conditioned on: none from a held-out box (redrawn)
    for (int tries = 0; is_held_out(spec_, &ag_[row * gd]); ++tries) {
      if (tries == 1000)
        throw Error("replay: 1000 draws found only held-out states of " + spec_.name +
                    " for subgoal candidates; hold out less of the goal space");
      row = random_row(rng);
    }
    obs_row(row, &out->cand_obs[static_cast<size_t>(i) * od]);
    for (int k = 0; k < gd; ++k) out->cand_goal[i * gd + k] = static_cast<float>(ag_[row * gd + k]);
  }
}

void ReplayBuffer::sample_achieved(int n, Rng& rng, std::vector<float>* out) const {
  if (transitions_ == 0) throw Error("replay: sample from an empty buffer");
  const int gd = spec_.goal_dim;
  out->resize(static_cast<size_t>(n) * gd);
  for (int i = 0; i < n; ++i) {
    const double* ag = &ag_[random_row(rng) * gd];
    for (int k = 0; k < gd; ++k) (*out)[i * gd + k] = static_cast<float>(ag[k]);
  }
}

namespace {
template <typename T>
void put(std::string* s, const T& v) {
  s->append(reinterpret_cast<const char*>(&v), sizeof(T));
}
struct Reader {
  const std::string& s;
  size_t pos;
  const std::string& source;
  template <typename T>
  T get() {
    if (pos + sizeof(T) > s.size()) throw Error(source + ": replay section is truncated");
    T v;
    std::memcpy(&v, s.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
};
}  // namespace

std::string ReplayBuffer::serialize() const {
  // Only the filled slots carry data (the ring fills from slot 0), so a young run's checkpoint is
  // small. Sizes are written so that a buffer of another shape is rejected on load.
  std::string s;
  const uint64_t filled = static_cast<uint64_t>(num_episodes());
  put(&s, static_cast<uint64_t>(slots_));
  put(&s, static_cast<uint64_t>(T_));
  put(&s, filled);
  put(&s, added_);
  put(&s, transitions_);
  auto put_prefix = [&](const auto& v, size_t per_slot) {
    s.append(reinterpret_cast<const char*>(v.data()), sizeof(v[0]) * per_slot * filled);
  };
  const size_t rows = T_ + 1;
  spec_.obs_bytes ? put_prefix(obs8_, rows * spec_.obs_dim)
                  : put_prefix(obs_, rows * spec_.obs_dim);
  put_prefix(ag_, rows * spec_.goal_dim);
  put_prefix(act_, static_cast<size_t>(T_) * spec_.act_dim);
  put_prefix(dg_, static_cast<size_t>(goals_per_slot_) * spec_.goal_dim);
  put_prefix(lengths_, 1);
  if (goal_obs_) put_prefix(dg_obs8_, spec_.obs_dim);
  return s;
}

void ReplayBuffer::deserialize(const std::string& bytes, const std::string& source) {
  Reader r{bytes, 0, source};
  uint64_t slots = r.get<uint64_t>(), T = r.get<uint64_t>(), filled = r.get<uint64_t>();
  if (slots != static_cast<uint64_t>(slots_) || T != static_cast<uint64_t>(T_) || filled > slots)
    throw Error(source +
                ": replay buffer shape differs from the config (capacity or episode "
                "length changed?)");
  added_ = r.get<long long>();
  transitions_ = r.get<long long>();
  auto get_prefix = [&](auto& v, size_t per_slot) {
    size_t n = sizeof(v[0]) * per_slot * filled;
    if (r.pos + n > bytes.size()) throw Error(source + ": replay section is truncated");
    std::memcpy(v.data(), bytes.data() + r.pos, n);
    r.pos += n;
  };
  const size_t rows = T_ + 1;
  spec_.obs_bytes ? get_prefix(obs8_, rows * spec_.obs_dim)
                  : get_prefix(obs_, rows * spec_.obs_dim);
  get_prefix(ag_, rows * spec_.goal_dim);
  get_prefix(act_, static_cast<size_t>(T_) * spec_.act_dim);
  get_prefix(dg_, static_cast<size_t>(goals_per_slot_) * spec_.goal_dim);
  get_prefix(lengths_, 1);
  if (goal_obs_) get_prefix(dg_obs8_, spec_.obs_dim);
  if (r.pos != bytes.size()) throw Error(source + ": replay section has trailing bytes");
}

}  // namespace dgrl
