// HRAC's adjacency training and manager update, pinned to the bit: a digest of everything they
// produce (losses, embedding distances, the manager's whole archive: psi's weights, its Adam
// moments, the manager's networks) after a fixed run at the adjacency network's real sizes
// (2 -> 3 x 128 -> 32, batches of 64, every pair of the cells each epoch). The speed-ups of
// HRACManager::train_adjacency and update must not move a single number
// (bench/results/hrac_cost.md), so the digests are compared with the ones the code gave before
// them. They hold for the BLAS kernel set they were recorded on (GEMM's rounding depends on it);
// on another the test prints its digests and skips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "learning/hrac.h"
#include "learning/td3_agent.h"
#include "learning/threads.h"
#include "test_util.h"
#include "tuning/blas.h"

namespace dgrl {
namespace {

// FNV-1a over bytes
struct Digest {
  uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, size_t n) {
    const auto* c = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ c[i]) * 1099511628211ull;
  }
  void add(double v) { bytes(&v, sizeof v); }
  void add(const std::string& s) { bytes(s.data(), s.size()); }
};

// the kernel set the pinned digests were recorded on
constexpr const char* kPinnedCore = "Haswell";
constexpr uint64_t kPinnedAdjacency = 0x57fdd84491fad336ull;
constexpr uint64_t kPinnedManager = 0x53ca9254f9fb7033ull;

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

void expect_pinned(uint64_t got, uint64_t pinned) {
  const BlasKernels k = blas_kernels();
  if (k.core != kPinnedCore)
    GTEST_SKIP() << "digest " << hex(got) << " on kernels " << k.describe() << ", pinned on "
                 << kPinnedCore;
  EXPECT_EQ(hex(got), hex(pinned));
}

EnvSpec spec() {
  EnvSpec s = toy_spec2d(10);
  s.sparse_reward = false;
  return s;
}

HRACSettings settings(int pairs_per_epoch) {
  HRACSettings h;  // the adjacency network's defaults: 3 x 128 -> 32, batch 64, lr 2e-4
  h.k = 5;
  h.scale = 4;
  h.hidden = {32, 32};
  h.batch_size = 16;
  h.adj_epochs = 2;
  h.adj_pairs_per_epoch = pairs_per_epoch;
  h.adj_interval = 100;
  return h;
}

// A random walk of `len` achieved goals in steps of up to 0.7 on the unit grid, within +-6:
// about fifty cells, with k-step adjacency among neighbours.
std::vector<double> walk(Rng& rng, int len) {
  std::vector<double> out;
  double x = rng.uniform(-6, 6), y = rng.uniform(-6, 6);
  for (int t = 0; t < len; ++t) {
    x = std::min(6.0, std::max(-6.0, x + rng.uniform(-0.7, 0.7)));
    y = std::min(6.0, std::max(-6.0, y + rng.uniform(-0.7, 0.7)));
    out.push_back(x);
    out.push_back(y);
  }
  return out;
}

void add_training(Digest& d, HRACManager& m, Rng& rng) {
  const ManagerStats st = m.train_adjacency(rng);
  d.add(st.adjacency_loss);
  d.add(static_cast<double>(st.adjacency_trainings));
  d.add(st.nonfinite);
  std::vector<double> a = walk(rng, 16), b = walk(rng, 16), dist(16);
  m.adjacency_distance(a.data(), b.data(), 16, dist.data());
  for (double v : dist) d.add(v);
  d.add(m.save());
}

uint64_t adjacency_digest() {
  pin_compute_threads();
  Digest d;
  for (int pairs_per_epoch : {0, 640}) {
    HRACManager m(spec(), settings(pairs_per_epoch), 21);
    Rng rng(22);
    for (int e = 0; e < 4; ++e) m.add_trajectory(walk(rng, 40), 40);
    add_training(d, m, rng);
    // a retraining over more cells goes on from psi's weights and Adam moments
    for (int e = 0; e < 3; ++e) m.add_trajectory(walk(rng, 40), 40);
    add_training(d, m, rng);
  }
  return d.h;
}

ManagerSegment segment(Rng& rng, int k) {
  ManagerSegment s;
  s.steps = k;
  s.ag0 = {rng.uniform(-5, 5), rng.uniform(-5, 5)};
  s.obs0 = {s.ag0[0], s.ag0[1], 0, 0};
  s.goal = {rng.uniform(-5, 5), rng.uniform(-5, 5)};
  s.subgoal = {rng.uniform(-4, 4), rng.uniform(-4, 4)};
  for (int t = 0; t < k; ++t) {
    for (double v : {s.ag0[0] + 0.3 * t, s.ag0[1], rng.uniform(-1, 1), rng.uniform(-1, 1)})
      s.obs.push_back(v);
    for (int j = 0; j < 2; ++j) s.actions.push_back(rng.uniform(-1, 1));
  }
  s.ag_end = {s.ag0[0] + 0.3 * k, s.ag0[1]};
  s.obs_end = {s.ag_end[0], s.ag_end[1], 0, 0};
  s.reward = -rng.uniform(0, 3);
  s.terminal = rng.uniform(0, 1) < 0.1;
  return s;
}

uint64_t manager_digest() {
  pin_compute_threads();
  const EnvSpec sp = spec();
  LowLevelSettings ls;
  ls.actor_critic.hidden = {32, 32};
  ls.vq.hidden = {16};
  ls.vq.codes = 8;
  auto quantizer = make_goal_quantizer(sp, ls.vq, 5);
  auto low = make_low_level(sp, ls, *quantizer);
  HRACManager m(sp, settings(0), 31);
  Rng rng(32);
  Digest d;
  for (int i = 0; i < 40; ++i) m.add_segment(segment(rng, i % 7 == 3 ? 3 : 5));
  auto update = [&] {
    const ManagerStats st = m.update(*low, rng);
    for (double v : {st.critic_loss, st.actor_loss, st.adj_loss, st.correction_kept}) d.add(v);
    d.add(st.nonfinite);
  };
  // the constraint applies before the first adjacency training, then with a trained psi
  for (int i = 0; i < 3; ++i) update();
  for (int e = 0; e < 3; ++e) m.add_trajectory(walk(rng, 40), 40);
  d.add(m.train_adjacency(rng).adjacency_loss);
  for (int i = 0; i < 3; ++i) update();
  const double obs[4] = {1, 2, 0, 0}, goal[2] = {3, -1};
  for (double v : m.propose(obs, goal, nullptr)) d.add(v);
  d.add(m.save());
  return d.h;
}

TEST(HRACPinned, AdjacencyTrainingGivesThePinnedNumbers) {
  const uint64_t got = adjacency_digest();
  EXPECT_EQ(got, adjacency_digest());
  expect_pinned(got, kPinnedAdjacency);
}

TEST(HRACPinned, ManagerUpdateGivesThePinnedNumbers) {
  const uint64_t got = manager_digest();
  EXPECT_EQ(got, manager_digest());
  expect_pinned(got, kPinnedManager);
}

// HRAC's discrete agent: noisy proposals filtered by the adjacency network, and the absolute
// subgoal clamped to the goal space.
TEST(HRACManager, NoisyGoalsKeepOnlyAdjacentProposalsAndClampedGoalsStayInTheSpace) {
  HRACSettings h = settings(0);
  h.noisy_goals = 20;
  h.clamp_goals = true;
  h.explore_noise = 3.0;
  HRACManager m(spec(), h, 41);
  Rng rng(42);
  const double obs[4] = {9, -1, 0, 0}, goal[2] = {3, -3}, ag[2] = {9, -1};
  // before the adjacency network has trained the filter is off: one noisy proposal
  const Vec plain = m.propose(obs, goal, ag, nullptr);
  EXPECT_NE(m.propose(obs, goal, ag, &rng), plain);
  for (int e = 0; e < 6; ++e) m.add_trajectory(walk(rng, 40), 40);
  m.train_adjacency(rng);
  const double within = 0.5 * (h.adj_margin_pos + h.adj_margin_neg);
  int filtered = 0, fallback = 0;
  for (int i = 0; i < 60; ++i) {
    const Vec rel = m.propose(obs, goal, ag, &rng);
    const double target[2] = {ag[0] + rel[0], ag[1] + rel[1]};
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(target[k], -10 - 1e-9);
      EXPECT_LE(target[k], 10 + 1e-9);
    }
    if (rel == m.propose(obs, goal, ag, nullptr)) {
      ++fallback;  // no candidate was adjacent: the noise-free proposal
      continue;
    }
    double d = 0;
    m.adjacency_distance(ag, target, 1, &d);
    EXPECT_LT(d, within) << "a kept proposal must be adjacent";
    ++filtered;
  }
  EXPECT_GT(filtered, 0);
  EXPECT_EQ(filtered + fallback, 60);
  // the clamp also holds without exploration: x = 9 plus up to +4 stays at 10 at most
  const Vec rel = m.propose(obs, goal, ag, nullptr);
  EXPECT_LE(ag[0] + rel[0], 10 + 1e-9);
}

}  // namespace
}  // namespace dgrl
