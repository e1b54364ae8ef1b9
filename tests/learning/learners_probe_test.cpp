// The learners' digest: one 64-bit hash per configuration of everything a learner shows (update
// statistics, actions, sampled actions, distances, codes, prototypes, subgoals, both archives'
// bytes, a reloaded learner's next updates, the non-finite guards' messages, HRAC's manager over
// it). Two learners of one seed must give one digest; with DGRL_LEARNERS_DIGEST=FILE the digests
// are also written to FILE, one "name hex" line each, so that two builds (before and after a
// refactoring) can be compared to the last bit with diff.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "learner_fixtures.h"
#include "learning/hrac.h"
#include "learning/ris_agent.h"
#include "learning/td3_agent.h"
#include "learning/threads.h"
#include "test_util.h"
#include "toy_batch.h"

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
  void add(float v) { bytes(&v, sizeof v); }
  void add(long long v) { bytes(&v, sizeof v); }
  void add(const std::string& s) {
    add(static_cast<long long>(s.size()));
    bytes(s.data(), s.size());
  }
  template <typename T>
  void add(const std::vector<T>& v) {
    add(static_cast<long long>(v.size()));
    for (const T& x : v) add(static_cast<double>(x));
  }
};

struct Config {
  std::string name;
  LowLevelSettings s;
  bool relative_spec = false;
};

std::vector<Config> configs() {
  std::vector<Config> out;
  for (const char* algo : {"td3", "sac", "ris"}) {
    const std::string a = algo;
    out.push_back({a + "/bottleneck", tiny_learner(a, true)});
    out.push_back({a + "/flat", tiny_learner(a, false)});
    Config cg{a + "/critic_grad", tiny_learner(a, true)};
    cg.s.vq.critic_grad = true;
    out.push_back(cg);
    Config nq{a + "/flat_no_quantizer", tiny_learner(a, false)};
    nq.s.train_quantizer = false;
    out.push_back(nq);
    for (bool b : {true, false}) {
      Config rel{a + (b ? "/relative_bottleneck" : "/relative_flat"), tiny_learner(a, b), true};
      rel.s.relative_goal = true;
      out.push_back(rel);
    }
  }
  Config hub{"td3/huber_decay", tiny_learner("td3", true)};
  hub.s.actor_critic.critic_loss = CriticLoss::kHuber;
  hub.s.actor_critic.critic_weight_decay = 1e-4;
  hub.s.actor_critic.policy_delay = 3;
  out.push_back(hub);
  return out;
}

EnvSpec spec_of(const Config& c) {
  EnvSpec sp = toy_spec2d();
  if (c.relative_spec) sp.achieved_in_obs = 0;
  return sp;
}

void add_stats(Digest& d, const LowLevelAgent& a, const UpdateStats& u) {
  d.add(u.critic_loss);
  d.add(u.actor_loss);
  d.add(u.q_mean);
  d.add(u.vq_commit);
  d.add(u.vq_recon);
  d.add(static_cast<long long>(u.restarted_codes));
  d.add(u.nonfinite);
  d.add(a.updates());
  if (const auto* r = dynamic_cast<const RISAgent*>(&a)) {
    const RISStats& s = r->last_stats();
    for (double v : {s.alpha, s.log_prob, s.kl, s.high_loss, s.adv_mean, s.rep_commit}) d.add(v);
  }
}

void add_behaviour(Digest& d, const LowLevelAgent& a, const GoalQuantizer& q, Rng& rng) {
  const bool bottleneck = a.settings().bottleneck;
  for (int i = 0; i < 4; ++i) {
    double obs[4] = {rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-3, 3), 0.5};
    Subgoal sg;
    sg.goal = {rng.uniform(-5, 5), rng.uniform(-5, 5)};
    double act[2], smp[2] = {9, 9};
    a.act(obs, sg, act);
    d.add(act[0]);
    d.add(act[1]);
    Rng r(static_cast<uint64_t>(40 + i));
    d.add(static_cast<long long>(a.act_sample(obs, sg, r, smp)));
    d.add(smp[0]);
    d.add(smp[1]);
    const CodeTuple code = q.encode(sg.goal.data());
    d.add(std::vector<int>(code.begin(), code.end()));
    Subgoal cs;
    cs.is_code = true;
    cs.code = code;
    cs.goal = q.decode(code);
    d.add(cs.goal);
    a.act(obs, cs, act);
    d.add(act[0]);
    d.add(act[1]);
    if (const auto* r2 = dynamic_cast<const RISAgent*>(&a))
      d.add(r2->predict_subgoal(obs, sg.goal.data()));
  }
  // batched: runs of repeated goals (act_batch shares their goal part) across a chunk of rows
  const int n = 24;
  std::vector<float> obs(n * 4), goals(n * 2), acts(n * 2), dist(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < 4; ++k) obs[i * 4 + k] = static_cast<float>(rng.uniform(-5, 5));
    for (int k = 0; k < 2; ++k)
      goals[i * 2 + k] =
          i % 3 == 0 || i == 0 ? static_cast<float>(rng.uniform(-5, 5)) : goals[(i - 1) * 2 + k];
  }
  a.act_batch(obs.data(), goals.data(), n, acts.data());
  a.distance_batch(obs.data(), goals.data(), n, dist.data());
  for (float v : acts) d.add(v);
  for (float v : dist) d.add(v);
  std::vector<double> g7(14);
  for (auto& v : g7) v = rng.uniform(-5, 5);
  std::vector<CodeTuple> codes;
  q.encode_batch(g7.data(), 7, &codes);
  for (const CodeTuple& c : codes) d.add(std::vector<int>(c.begin(), c.end()));
  const VQStats vs = q.stats();
  d.add(vs.used_codes);
  d.add(vs.perplexity);
  if (bottleneck) {
    Subgoal bad;
    bad.is_code = true;
    bad.code = CodeTuple(1, 0);
    bad.goal = {0, 0};
    double act[2];
    d.add(error_of([&] { a.act(g7.data(), bad, act); }));
  }
}

uint64_t digest_of(const Config& c) {
  pin_compute_threads();
  const EnvSpec sp = spec_of(c);
  Digest d;
  auto a = make_learner(sp, c.s, 7);
  d.add(a->save());
  Rng ra(1), data(2), probe(3);
  for (int i = 0; i < 7; ++i) add_stats(d, *a, a->update(toy_batch(data, 16, true), ra));
  add_behaviour(d, *a, *a.quantizer, probe);
  const std::string full = a->save(), policy = a->save_policy();
  d.add(full);
  d.add(policy);
  // a learner loaded from the full archive goes on as the original
  auto b = make_learner(sp, c.s, 99);
  b->load(full, "full");
  Rng rb = ra;
  for (int i = 0; i < 3; ++i) {
    const Batch batch = toy_batch(data, 16, true);
    add_stats(d, *a, a->update(batch, ra));
    add_stats(d, *b, b->update(batch, rb));
  }
  d.add(b->save());
  // one loaded from the policy alone acts, and trains on from fresh optimizers
  auto p = make_learner(sp, c.s, 98);
  p->load(policy, "policy");
  Rng pp(3);
  add_behaviour(d, *p, *p.quantizer, pp);
  Rng rp(5);
  add_stats(d, *p, p->update(toy_batch(data, 16, true), rp));
  d.add(p->save());
  // the non-finite guards: what they name, and that nothing moved
  Batch nan_input = toy_batch(data, 16, true);
  nan_input.reward[3] = std::numeric_limits<float>::quiet_NaN();
  add_stats(d, *a, a->update(nan_input, ra));
  Batch huge = toy_batch(data, 16, true);
  for (auto& v : huge.obs) v = 1e30f;
  add_stats(d, *a, a->update(huge, ra));
  Batch big_goal = toy_batch(data, 16, true);
  for (auto& v : big_goal.goal) v = 3e37f;
  add_stats(d, *a, a->update(big_goal, ra));
  d.add(a->save());
  // HRAC's manager over this learner: its off-policy correction asks for batched actions
  HRACSettings h;
  h.k = 4;
  h.scale = 4;
  h.hidden = {32, 32};
  h.batch_size = 8;
  h.adj_hidden = 16;
  h.adj_embedding = 8;
  h.adj_epochs = 2;
  h.adj_pairs_per_epoch = 64;
  h.adj_interval = 20;
  HRACManager m(sp, h, 11);
  Rng hr(12);
  for (int seg = 0; seg < 12; ++seg) {
    ManagerSegment s;
    s.steps = 4;
    s.ag0 = {hr.uniform(-5, 5), hr.uniform(-5, 5)};
    s.obs0 = {s.ag0[0], s.ag0[1], 0, 0};
    s.goal = {hr.uniform(-5, 5), hr.uniform(-5, 5)};
    s.subgoal = {hr.uniform(-4, 4), hr.uniform(-4, 4)};
    std::vector<double> traj;
    for (int t = 0; t < 4; ++t) {
      for (double v : {s.ag0[0] + 0.2 * t, s.ag0[1], hr.uniform(-1, 1), hr.uniform(-1, 1)})
        s.obs.push_back(v);
      for (int k = 0; k < 2; ++k) s.actions.push_back(hr.uniform(-1, 1));
      traj.push_back(s.ag0[0] + 0.2 * t);
      traj.push_back(s.ag0[1]);
    }
    s.ag_end = {s.ag0[0] + 0.6, s.ag0[1]};
    s.obs_end = {s.ag_end[0], s.ag_end[1], 0, 0};
    s.reward = -1;
    m.add_segment(s);
    m.add_trajectory(traj, 4);
  }
  for (int i = 0; i < 3; ++i) {
    if (m.adjacency_due()) d.add(m.train_adjacency(hr).adjacency_loss);
    const ManagerStats ms = m.update(*a, hr);
    for (double v : {ms.critic_loss, ms.actor_loss, ms.adj_loss, ms.correction_kept}) d.add(v);
    d.add(ms.nonfinite);
  }
  const double obs[4] = {1, 2, 0, 0}, goal[2] = {3, -1};
  d.add(m.propose(obs, goal, nullptr));
  d.add(m.save());
  d.add(m.save_policy());
  HRACManager m2(sp, h, 13);
  m2.load(m.save(), "manager");
  d.add(m2.update(*a, hr).critic_loss);
  d.add(m2.save());
  // archives of another config (last: a failed load leaves the learner unfit)
  LowLevelSettings other = c.s;
  other.actor_critic.hidden = {16};
  auto o = make_learner(sp, other, 1);
  d.add(error_of([&] { a->load(o->save(), "other.bin"); }));
  return d.h;
}

std::string hex(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

TEST(LearnersDigest, OneSeedOneDigestForEveryConfiguration) {
  const char* path = std::getenv("DGRL_LEARNERS_DIGEST");
  std::ofstream file;
  if (path) file.open(path);
  for (const Config& c : configs()) {
    SCOPED_TRACE(c.name);
    const uint64_t x = digest_of(c);
    EXPECT_EQ(x, digest_of(c));
    if (file) file << c.name << " " << hex(x) << "\n";
  }
}

}  // namespace
}  // namespace dgrl
