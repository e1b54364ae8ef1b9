#pragma once
// HRAC's learned high level (Zhang et al., NeurIPS 2020), over any LowLevelAgent:
//   - a TD3 manager that proposes a subgoal relative to the achieved goal every k steps
//     (bounded to +-scale per goal dimension), rewarded with the k steps' env rewards times
//     reward_scale;
//   - HIRO's off-policy correction: when a stored manager transition is replayed, its subgoal is
//     replaced by the candidate (the original, the achieved difference, `correction_samples`
//     Gaussian draws around it with std 0.5 * scale) under which the *current* low level's
//     deterministic actions best explain the stored actions (max of -sum ||a - mu(s, g)||^2);
//   - the adjacency network psi (goal space -> 32-d) trained with the contrastive loss on k-step
//     adjacency of grid cells visited in training, and the adjacency constraint on the manager's
//     actor: coeff * mean(max(0, ||psi(ag) - psi(ag + subgoal)|| - (m+ + m-) / 2)).
// The low level is handed the *absolute* subgoal ag_t + g, kept fixed for the k steps (which is
// what HIRO's goal transition g' = s + g - s' amounts to). With low.relative_goal (the HRAC configs
// set it) it sees that subgoal minus its x, y and not x, y themselves, as HRAC's controller (its
// no_xy); without it, the absolute subgoal and the full observation. With the DGRL bottleneck the
// subgoal passes through its code (z_q, or its decoded prototype with relative_goal). Like HRAC's
// controller it learns to reach the manager's subgoals when the config sets
// replay.goal_source=subgoal (the HRAC configs do, without HER).
// Torch-free facade: the networks live in hrac.cpp.
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "core/rng.h"
#include "learning/low_level.h"

namespace dgrl {

struct HRACSettings {
  int k = 10;                         // manager_propose_freq: env steps per subgoal
  double scale = 10;                  // subgoal bound on goal dims 0 and 1 (HRAC: +-10)
  double scale_extra = 0.5;           // bound on further goal dims (AntFall's z: +-0.5)
  std::vector<int> hidden{300, 300};  // manager actor and critic hidden sizes
  double actor_lr = 1e-4;
  double critic_lr = 1e-3;
  double critic_weight_decay = 1e-4;
  double gamma = 0.99;  // manager discount (per proposal)
  double tau = 0.005;
  int batch_size = 128;
  int policy_delay = 1;            // critic updates per actor/target update (HRAC: 1)
  double target_noise = 0.2;       // target smoothing noise std (world units, HRAC's hrac.py)
  double target_noise_clip = 0.5;  // its clip (world units)
  // Deviation from HRAC, off by default: target_noise and its clip are fractions of the scale
  // (0.2 x 10 = 2.0 on AntMaze) rather than world units.
  bool target_noise_scaled = false;
  double explore_noise = 1.0;  // Gaussian exploration std of proposals (world units)
  // HRAC's discrete agent (agent.py sample_adjacent_subgoal, main.py n_noisy_goals 20): in
  // training, draw this many noisy proposals, keep those whose adjacency embedding lies within
  // (adj_margin_pos + adj_margin_neg) / 2 of the achieved goal's, take one of them uniformly, or
  // the noise-free proposal when none is kept. Only once the adjacency network has trained.
  // 0: one noisy proposal, unfiltered (HRAC's continuous agent).
  int noisy_goals = 0;
  // HRAC's discrete agent clamps its absolute goal to the grid (model.py): the absolute subgoal
  // (achieved + relative) is clamped to the goal space's bounds, noise included. false: the
  // relative bound alone (HRAC's continuous agent).
  bool clamp_goals = false;
  double reward_scale = 0.1;     // man_rew_scale (0.1 AntMaze/AntPush/AntFall, 1 sparse)
  long long buffer = 200000;     // manager transitions kept
  int updates_per_proposal = 1;  // manager updates per k env steps
  bool correction = true;        // HIRO off-policy correction
  int correction_samples = 10;   // Gaussian candidates (plus the original and the difference)
  // adjacency network
  bool adjacency = true;
  int adj_hidden = 128;    // 3 hidden layers of this size
  int adj_embedding = 32;  // embedding size
  double adj_lr = 2e-4;    // Adam
  int adj_epochs = 25;     // epochs per (re)training
  int adj_batch = 64;      // pairs per step
  // 0: every pair i < j of the cells seen so far, shuffled, once per epoch (HRAC's
  // MetricDataset). Deviation when > 0: this many sampled pairs per epoch, half adjacent.
  int adj_pairs_per_epoch = 0;
  long long adj_interval = 50000;  // training states collected between (re)trainings
  double adj_cell = 1.0;           // grid cell (world units) that discretizes goals
  int adj_max_cells = 1500;        // cells the adjacency matrix holds (HRAC: 1500)
  double adj_margin_pos = 1.0;     // m+: adjacent pairs closer than this
  double adj_margin_neg = 1.2;     // m-: non-adjacent pairs farther than this
  double adj_coeff = 20;           // goal_loss_coeff of the constraint on the manager
  // Deviation from HRAC, off by default: the constraint waits for the first adjacency training
  // (HRAC applies it from step 0, with the network still at its initial weights).
  bool adj_wait_for_training = false;
};

struct ManagerStats {
  double critic_loss = 0;
  double actor_loss = 0;
  double adj_loss = 0;         // constraint term of the last actor update
  double correction_kept = 0;  // share of replayed subgoals the correction left unchanged
  double adjacency_loss = 0;   // contrastive loss of the last adjacency training epoch
  long long adjacency_trainings = 0;
  std::string nonfinite;  // as UpdateStats::nonfinite
};

// One manager decision interval as the rollout saw it.
struct ManagerSegment {
  Vec obs0, goal, subgoal;      // observation and episode goal at the proposal; relative subgoal
  Vec ag0, ag_end, obs_end;     // achieved goal at the proposal and after the last step; last obs
  std::vector<double> obs;      // steps x obs_dim: observations the low level acted on
  std::vector<double> actions;  // steps x act_dim
  int steps = 0;
  double reward = 0;      // sum of env rewards over the steps
  bool terminal = false;  // the episode's task ended (success) inside the segment
};

class HRACManager {
 public:
  HRACManager(const EnvSpec& spec, const HRACSettings& settings, uint64_t seed);
  ~HRACManager();
  HRACManager(const HRACManager&) = delete;
  HRACManager& operator=(const HRACManager&) = delete;

  const HRACSettings& settings() const;
  // Relative subgoal for obs and goal: deterministic, or with exploration noise from rng.
  // achieved (the achieved goal, goal_dim values; may be null) is what clamp_goals and
  // noisy_goals need: without it both are off for this proposal.
  Vec propose(const double* obs, const double* goal, const double* achieved, Rng* explore) const;
  Vec propose(const double* obs, const double* goal, Rng* explore) const {
    return propose(obs, goal, nullptr, explore);
  }
  // Per-dimension bound of the relative subgoal.
  const Vec& scale() const;

  void add_segment(const ManagerSegment& seg);
  // achieved goals of one training episode, in order, for the adjacency labels
  void add_trajectory(const std::vector<double>& achieved, int count);
  long long transitions() const;

  // One manager TD3 update (no-op before batch_size transitions); low is the current low level
  // for the off-policy correction.
  ManagerStats update(const LowLevelAgent& low, Rng& rng);
  // true when adj_interval training states were collected since the last (re)training
  bool adjacency_due() const;
  ManagerStats train_adjacency(Rng& rng);
  // embedding distance ||psi(a) - psi(b)|| for n pairs (n x goal_dim each)
  void adjacency_distance(const double* a, const double* b, int n, double* out) const;
  bool adjacency_trained() const;
  long long updates() const;

  std::string save() const;
  // The networks alone (actor, critics, adjacency network), without targets, optimizer moments,
  // replay or adjacency cells, for `dgrl export`; load() takes either, and a manager loaded
  // from it proposes subgoals but has nothing to train on.
  std::string save_policy() const;
  void load(const std::string& bytes, const std::string& source);

 private:
  std::string archive(bool policy_only) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dgrl
