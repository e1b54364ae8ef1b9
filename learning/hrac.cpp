#include "learning/hrac.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.h"
#include "learning/actor_critic.h"
#include "learning/adam.h"
#include "learning/hrac_contrastive.h"
#include "learning/hrac_impl.h"
#include "learning/nets.h"

namespace dgrl {

namespace {

// the rows idx of a replay array (index_select copies them out of the viewed buffer)
torch::Tensor rows_of(const std::vector<float>& v, const torch::Tensor& idx, int cols) {
  auto all = torch::from_blob(const_cast<float*>(v.data()),
                              {static_cast<int64_t>(v.size() / std::max(cols, 1)), cols});
  return all.index_select(0, idx);
}

}  // namespace

HRACManager::HRACManager(const EnvSpec& spec, const HRACSettings& settings, uint64_t seed)
    : impl_(std::make_unique<Impl>(spec, settings, seed)) {}
HRACManager::~HRACManager() = default;

const HRACSettings& HRACManager::settings() const { return impl_->s; }
const Vec& HRACManager::scale() const { return impl_->scale; }
long long HRACManager::transitions() const { return impl_->size(); }
long long HRACManager::updates() const { return impl_->updates; }
bool HRACManager::adjacency_trained() const { return impl_->adjacency_trainings > 0; }
bool HRACManager::adjacency_due() const {
  return impl_->s.adjacency && impl_->pending_states >= impl_->s.adj_interval;
}

Vec HRACManager::propose(const double* obs, const double* goal, const double* achieved,
                         Rng* explore) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto sg =
      m.pi(m.ac.actor, m.norm_obs(to_tensor(obs, 1, m.od)), m.norm_goal(to_tensor(goal, 1, m.gd)))
          .contiguous();
  const Vec base(sg.data_ptr<float>(), sg.data_ptr<float>() + m.gd);
  // the absolute subgoal inside the goal space's bounds
  auto clamp_abs = [&](Vec& rel) {
    if (!m.s.clamp_goals || !achieved) return;
    for (int i = 0; i < m.gd; ++i)
      rel[i] =
          std::clamp(achieved[i] + rel[i], m.spec.goal_low[i], m.spec.goal_high[i]) - achieved[i];
  };
  auto noisy = [&] {
    Vec v = base;
    for (int i = 0; i < m.gd; ++i)
      v[i] = std::clamp(v[i] + m.s.explore_noise * explore->normal(), -m.scale[i], m.scale[i]);
    clamp_abs(v);
    return v;
  };
  Vec out = base;
  if (!explore) {
    clamp_abs(out);
  } else if (m.s.noisy_goals > 0 && achieved && adjacency_trained()) {
    const int n = m.s.noisy_goals;
    std::vector<Vec> cand;
    std::vector<double> rows(static_cast<size_t>(n + 1) * m.gd);
    for (int i = 0; i < m.gd; ++i) rows[i] = achieved[i];
    for (int c = 0; c < n; ++c) {
      cand.push_back(noisy());
      for (int i = 0; i < m.gd; ++i) rows[(c + 1) * m.gd + i] = achieved[i] + cand.back()[i];
    }
    auto e = m.embed(to_tensor(rows.data(), n + 1, m.gd));
    auto d = (e.narrow(0, 1, n) - e.narrow(0, 0, 1)).pow(2).sum(1).sqrt().contiguous();
    const double within = 0.5 * (m.s.adj_margin_pos + m.s.adj_margin_neg);
    std::vector<int> kept;
    for (int c = 0; c < n; ++c)
      if (d.data_ptr<float>()[c] < within) kept.push_back(c);
    if (kept.empty()) {
      clamp_abs(out);
    } else {
      out = cand[kept[explore->index(kept.size())]];
    }
  } else {
    out = noisy();
  }
  return out;
}

void HRACManager::add_segment(const ManagerSegment& seg) {
  Impl& m = *impl_;
  if (seg.steps <= 0 || seg.steps > m.k)
    throw Error("hrac: segment of " + std::to_string(seg.steps) +
                " steps (k = " + std::to_string(m.k) + ")");
  const size_t slot = static_cast<size_t>(m.added % m.cap);
  ++m.added;
  m.grow_replay();
  auto put = [](std::vector<float>& dst, size_t at, const double* src, size_t n) {
    for (size_t i = 0; i < n; ++i) dst[at + i] = static_cast<float>(src[i]);
  };
  const size_t od = m.od, gd = m.gd, ad = m.ad, k = m.k;
  put(m.r_obs0, slot * od, seg.obs0.data(), od);
  put(m.r_goal, slot * gd, seg.goal.data(), gd);
  put(m.r_sg, slot * gd, seg.subgoal.data(), gd);
  put(m.r_ag0, slot * gd, seg.ag0.data(), gd);
  put(m.r_agend, slot * gd, seg.ag_end.data(), gd);
  put(m.r_obsend, slot * od, seg.obs_end.data(), od);
  std::fill(m.r_obs.begin() + slot * k * od, m.r_obs.begin() + (slot + 1) * k * od, 0.f);
  std::fill(m.r_act.begin() + slot * k * ad, m.r_act.begin() + (slot + 1) * k * ad, 0.f);
  put(m.r_obs, slot * k * od, seg.obs.data(), seg.steps * od);
  put(m.r_act, slot * k * ad, seg.actions.data(), seg.steps * ad);
  m.r_rew[slot] = static_cast<float>(seg.reward);
  m.r_term[slot] = seg.terminal ? 1.f : 0.f;
  m.r_steps[slot] = static_cast<float>(seg.steps);
}

void HRACManager::add_trajectory(const std::vector<double>& achieved, int count) {
  Impl& m = *impl_;
  if (!m.s.adjacency || count <= 0) return;
  for (size_t i = 0; i < static_cast<size_t>(count) * m.gd; ++i)
    m.pending.push_back(static_cast<float>(achieved[i]));
  m.pending_len.push_back(static_cast<float>(count));
  m.pending_states += count;
}

ManagerStats HRACManager::update(const LowLevelAgent& low, Rng& rng) {
  Impl& m = *impl_;
  const HRACSettings& s = m.s;
  ManagerStats st;
  const long long have = m.size();
  if (have < s.batch_size) return st;
  const int B = s.batch_size, od = m.od, gd = m.gd, ad = m.ad, k = m.k;
  std::vector<int64_t> idx(B);
  for (auto& i : idx) i = static_cast<int64_t>(rng.index(static_cast<uint64_t>(have)));
  const torch::Tensor idx_t = torch::from_blob(idx.data(), {B}, torch::kInt64);
  auto obs0 = rows_of(m.r_obs0, idx_t, od), goal = rows_of(m.r_goal, idx_t, gd);
  auto sg = rows_of(m.r_sg, idx_t, gd), ag0 = rows_of(m.r_ag0, idx_t, gd);
  auto agend = rows_of(m.r_agend, idx_t, gd), obsend = rows_of(m.r_obsend, idx_t, od);
  auto rew = rows_of(m.r_rew, idx_t, 1), term = rows_of(m.r_term, idx_t, 1);

  if (s.correction) {
    // Candidates per transition: the stored subgoal, the achieved difference, and Gaussian draws
    // around the difference; each is scored by how well the current low level reproduces the
    // stored actions when chasing ag0 + candidate.
    const int C = 2 + s.correction_samples;
    std::vector<float> cand(static_cast<size_t>(B) * C * gd);
    auto sga = sg.contiguous(), diff = (agend - ag0).contiguous();
    const float* ps = sga.data_ptr<float>();
    const float* pd = diff.data_ptr<float>();
    for (int b = 0; b < B; ++b)
      for (int c = 0; c < C; ++c)
        for (int i = 0; i < gd; ++i) {
          double v = c == 0 ? ps[b * gd + i] : pd[b * gd + i];
          if (c >= 2) v += 0.5 * m.scale[i] * rng.normal();
          cand[(static_cast<size_t>(b) * C + c) * gd + i] =
              static_cast<float>(std::clamp(v, -m.scale[i], m.scale[i]));
        }
    const size_t rows = static_cast<size_t>(B) * C * k;
    // the low level's inputs and actions for every candidate and step, kept between updates
    std::vector<float>& in_obs = m.corr_obs;
    std::vector<float>& in_goal = m.corr_goal;
    std::vector<float>& out = m.corr_act;
    in_obs.resize(rows * od);
    in_goal.resize(rows * gd);
    out.resize(rows * ad);
    auto ag0a = ag0.contiguous();
    const float* pa = ag0a.data_ptr<float>();
    for (int b = 0; b < B; ++b) {
      const float* so = &m.r_obs[static_cast<size_t>(idx[b]) * k * od];
      for (int c = 0; c < C; ++c)
        for (int t = 0; t < k; ++t) {
          size_t r = (static_cast<size_t>(b) * C + c) * k + t;
          std::copy(so + t * od, so + (t + 1) * od, &in_obs[r * od]);
          for (int i = 0; i < gd; ++i)
            in_goal[r * gd + i] = pa[b * gd + i] + cand[(static_cast<size_t>(b) * C + c) * gd + i];
        }
    }
    low.act_batch(in_obs.data(), in_goal.data(), static_cast<int>(rows), out.data());
    std::vector<float> chosen(static_cast<size_t>(B) * gd);
    int kept = 0;
    for (int b = 0; b < B; ++b) {
      const int steps = static_cast<int>(m.r_steps[idx[b]]);
      const float* sa = &m.r_act[static_cast<size_t>(idx[b]) * k * ad];
      int best = 0;
      double best_score = -1e300;
      for (int c = 0; c < C; ++c) {
        double score = 0;
        for (int t = 0; t < steps; ++t) {
          const float* a = &out[((static_cast<size_t>(b) * C + c) * k + t) * ad];
          for (int j = 0; j < ad; ++j) score -= (a[j] - sa[t * ad + j]) * (a[j] - sa[t * ad + j]);
        }
        if (score > best_score) {
          best_score = score;
          best = c;
        }
      }
      kept += best == 0;
      std::copy(&cand[(static_cast<size_t>(b) * C + best) * gd],
                &cand[(static_cast<size_t>(b) * C + best + 1) * gd], &chosen[b * gd]);
    }
    sg = to_tensor(chosen, B, gd);
    st.correction_kept = static_cast<double>(kept) / B;
  }

  auto on = m.norm_obs(obs0), gn = m.norm_goal(goal), onext = m.norm_obs(obsend);
  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    std::vector<float> noise(static_cast<size_t>(B) * gd);
    for (int b = 0; b < B; ++b)
      for (int i = 0; i < gd; ++i) {
        const double unit = s.target_noise_scaled ? m.scale[i] : 1.0;
        double e = rng.normal() * s.target_noise * unit;
        double c = s.target_noise_clip * unit;
        noise[b * gd + i] = static_cast<float>(std::clamp(e, -c, c));
      }
    auto na = torch::max(
        torch::min(m.pi(m.ac.actor_t, onext, gn) + to_tensor(noise, B, gd), m.scale_t), -m.scale_t);
    auto qt = m.ac.min_q_target(m.critic_in(onext, gn, na));
    y = rew * s.reward_scale + (1 - term) * s.gamma * qt;
  }
  auto in = m.critic_in(on, gn, sg);
  auto critic_loss = m.ac.regress(in, y, /*huber=*/true).loss;
  if (!all_finite(critic_loss)) {
    st.nonfinite = "manager critic loss";
    return st;
  }
  m.ac.critic_opt->zero_grad();
  critic_loss.backward();
  if (!m.ac.critic_opt->grads_finite()) {
    m.ac.critic_opt->zero_grad();
    st.nonfinite = "manager critic gradient";
    return st;
  }
  m.ac.critic_opt->step();
  ++m.updates;

  if (m.updates % s.policy_delay == 0) {
    torch::Tensor actor_loss, adj_loss;
    {
      // The actor's loss passes through q1 and psi; their weight gradients would be thrown away
      // (psi is trained by its own contrastive loss only).
      FrozenParams critic_fixed(*m.ac.q1), psi_fixed(*m.psi);
      auto a = m.pi(m.ac.actor, on, gn);
      actor_loss = -m.ac.q1->forward(m.critic_in(on, gn, a)).mean();
      if (s.adjacency && (m.adjacency_trainings > 0 || !s.adj_wait_for_training)) {
        // the subgoal must stay within k steps of the achieved goal in the learned embedding
        auto d = (m.embed(ag0) - m.embed(ag0 + a)).pow(2).sum(1).add(1e-12).sqrt();
        adj_loss = torch::relu(d - 0.5 * (s.adj_margin_pos + s.adj_margin_neg)).mean();
        actor_loss = actor_loss + s.adj_coeff * adj_loss;
      }
      if (!guarded_step(*m.ac.actor_opt, actor_loss, "manager actor", &st.nonfinite)) return st;
    }
    m.last_actor_loss = actor_loss.item<double>();
    m.last_adj_loss = adj_loss.defined() ? adj_loss.item<double>() : 0;
    m.ac.soft_update_actor(s.tau);
    m.ac.soft_update_critics(s.tau);
  }
  st.critic_loss = critic_loss.item<double>();
  st.actor_loss = m.last_actor_loss;
  st.adj_loss = m.last_adj_loss;
  st.adjacency_loss = m.last_adjacency_loss;
  st.adjacency_trainings = m.adjacency_trainings;
  return st;
}

ManagerStats HRACManager::train_adjacency(Rng& rng) {
  Impl& m = *impl_;
  const HRACSettings& s = m.s;
  ManagerStats st;
  const int gd = m.gd, M = s.adj_max_cells;
  // labels: cells within k - 1 steps of each other in one trajectory are adjacent
  size_t at = 0;
  std::vector<int> cells;
  for (float lenf : m.pending_len) {
    const int len = static_cast<int>(lenf);
    cells.assign(len, -1);
    for (int t = 0; t < len; ++t) cells[t] = m.cell_of(&m.pending[(at + t) * gd], true);
    for (int i = 0; i < len; ++i)
      for (int j = i + 1; j < std::min(len, i + s.k); ++j)
        if (cells[i] >= 0 && cells[j] >= 0) {
          m.adj[static_cast<size_t>(cells[i]) * M + cells[j]] = 1;
          m.adj[static_cast<size_t>(cells[j]) * M + cells[i]] = 1;
        }
    at += len;
  }
  m.pending.clear();
  m.pending_len.clear();
  m.pending_states = 0;
  const int n = static_cast<int>(m.cell_index.size());
  if (n < 2) return st;
  // psi's inputs, every cell's centre normalized once: (g - centre) / half is elementwise, so a
  // row gathered from here has the bits that embed() gives the same row in a batch, and what is
  // left per step is psi and the loss (bench/results/hrac_cost.md).
  torch::Tensor centers;
  {
    torch::NoGradGuard no_grad;
    centers = m.norm_goal(to_tensor(m.cell_center, n, gd)).contiguous();
  }
  const float* pc = centers.data_ptr<float>();
  // The pairs of an epoch: HRAC's MetricDataset (every pair i < j, labelled by the adjacency
  // matrix, shuffled, the last batch partial), or with adj_pairs_per_epoch > 0 that many drawn
  // pairs, every other one adjacent (a cheaper deviation for arenas with many cells).
  const bool all_pairs = s.adj_pairs_per_epoch == 0;
  std::vector<std::pair<int, int>> pairs, pos;
  if (all_pairs) {
    pairs.reserve(static_cast<size_t>(n) * (n - 1) / 2);
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) pairs.emplace_back(i, j);
  } else {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j && m.adj[static_cast<size_t>(i) * M + j]) pos.emplace_back(i, j);
  }
  const long long per_epoch = all_pairs ? static_cast<long long>(pairs.size())
                                        : static_cast<long long>(s.adj_pairs_per_epoch);
  const long long batches = std::max(1LL, (per_epoch + s.adj_batch - 1) / s.adj_batch);
  // One batch's inputs and labels, rewritten in place each step: autograd reads what it saved
  // of them in that step's backward, before the next step writes. The label's complement is
  // stored rather than computed (1 - 0 and 1 - 1 are exact, so the loss has the same bits).
  const int B = s.adj_batch;
  torch::Tensor xa_all = torch::empty({B, gd}), xb_all = torch::empty({B, gd});
  torch::Tensor lab_all = torch::empty({B}), unlab_all = torch::empty({B});
  double epoch_loss = 0;
  for (int e = 0; e < s.adj_epochs; ++e) {
    epoch_loss = 0;
    if (all_pairs)  // Fisher-Yates from the run's sampling stream
      for (size_t i = pairs.size(); i > 1; --i) std::swap(pairs[i - 1], pairs[rng.index(i)]);
    for (long long it = 0; it < batches; ++it) {
      const long long first = it * s.adj_batch;
      const int rows = static_cast<int>(std::min<long long>(s.adj_batch, per_epoch - first));
      auto part = [&](const torch::Tensor& t) { return rows == B ? t : t.narrow(0, 0, rows); };
      const torch::Tensor xa = part(xa_all), xb = part(xb_all), lab = part(lab_all),
                          unlab = part(unlab_all);
      float* pa = xa.data_ptr<float>();
      float* pb = xb.data_ptr<float>();
      float* pl = lab.data_ptr<float>();
      float* pu = unlab.data_ptr<float>();
      for (int r = 0; r < rows; ++r) {
        int a, b;
        if (all_pairs) {
          a = pairs[first + r].first;
          b = pairs[first + r].second;
        } else if (r % 2 == 0 && !pos.empty()) {
          const auto p = pos[rng.index(pos.size())];
          a = p.first;
          b = p.second;
        } else {
          a = static_cast<int>(rng.index(n));
          b = static_cast<int>(rng.index(n));
        }
        std::copy(pc + static_cast<size_t>(a) * gd, pc + static_cast<size_t>(a + 1) * gd,
                  pa + static_cast<size_t>(r) * gd);
        std::copy(pc + static_cast<size_t>(b) * gd, pc + static_cast<size_t>(b + 1) * gd,
                  pb + static_cast<size_t>(r) * gd);
        const bool adjacent = m.adj[static_cast<size_t>(a) * M + b] != 0;
        pl[r] = adjacent ? 1.f : 0.f;
        pu[r] = adjacent ? 0.f : 1.f;
      }
      // psi by autograd; the loss and its gradient at the embeddings by hand, with the bits the
      // graph of the loss would give (hrac_contrastive.h)
      auto ea = m.psi->forward(xa);
      auto eb = m.psi->forward(xb);
      torch::Tensor grad_a, grad_b;
      const float value =
          contrastive_loss(ea, eb, pl, pu, s.adj_margin_pos, s.adj_margin_neg, &grad_a, &grad_b);
      if (!std::isfinite(value)) {
        st.nonfinite = "adjacency loss";
        return st;
      }
      m.psi_opt->zero_grad();
      torch::autograd::backward({ea, eb}, {grad_a, grad_b});
      if (!m.psi_opt->grads_finite()) {
        m.psi_opt->zero_grad();
        st.nonfinite = "adjacency gradient";
        return st;
      }
      m.psi_opt->step();
      epoch_loss += static_cast<double>(value) / static_cast<double>(batches);
    }
  }
  ++m.adjacency_trainings;
  m.last_adjacency_loss = epoch_loss;
  st.adjacency_loss = epoch_loss;
  st.adjacency_trainings = m.adjacency_trainings;
  return st;
}

void HRACManager::adjacency_distance(const double* a, const double* b, int n, double* out) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto d = (m.embed(to_tensor(a, n, m.gd)) - m.embed(to_tensor(b, n, m.gd)))
               .pow(2)
               .sum(1)
               .sqrt()
               .contiguous();
  for (int i = 0; i < n; ++i) out[i] = d.data_ptr<float>()[i];
}

}  // namespace dgrl
