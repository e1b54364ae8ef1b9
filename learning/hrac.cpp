#include "learning/hrac.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "core/error.h"
#include "learning/actor_critic.h"
#include "learning/adam.h"
#include "learning/hrac_contrastive.h"
#include "learning/nets.h"

namespace dgrl {

namespace {

// the rows idx of a replay array (index_select copies them out of the viewed buffer)
torch::Tensor rows_of(const std::vector<float>& v, const torch::Tensor& idx, int cols) {
  auto all = torch::from_blob(const_cast<float*>(v.data()),
                              {static_cast<int64_t>(v.size() / std::max(cols, 1)), cols});
  return all.index_select(0, idx);
}

void put_vec(torch::serialize::OutputArchive& ar, const std::string& key,
             const std::vector<float>& v) {
  ar.write(
      key,
      torch::from_blob(const_cast<float*>(v.data()), {static_cast<int64_t>(v.size())}).clone());
}

void get_vec(torch::serialize::InputArchive& ar, const std::string& key, std::vector<float>* v) {
  torch::Tensor t;
  ar.read(key, t);
  t = t.contiguous();
  if (t.numel() != static_cast<int64_t>(v->size()))
    throw c10::Error({__func__, __FILE__, __LINE__}, key + " has another size");
  std::copy(t.data_ptr<float>(), t.data_ptr<float>() + t.numel(), v->begin());
}

}  // namespace

struct HRACManager::Impl {
  EnvSpec spec;
  HRACSettings s;
  int od, gd, ad, k;
  Vec scale;
  torch::Tensor scale_t;                 // 1 x gd
  torch::Tensor goal_center, goal_half;  // 1 x gd
  torch::Tensor obs_offset, obs_scale;   // 1 x od
  ActorCritic ac;  // the TD3 manager: obs + goal -> relative subgoal; critics also see the subgoal
  torch::nn::Sequential psi{nullptr};
  std::unique_ptr<FusedAdam> psi_opt;
  long long updates = 0;
  double last_actor_loss = 0, last_adj_loss = 0, last_adjacency_loss = 0;
  long long adjacency_trainings = 0;

  // manager replay: a ring of `cap` segments, float32
  long long cap = 0, added = 0;
  std::vector<float> r_obs0, r_goal, r_sg, r_ag0, r_agend, r_obsend, r_obs, r_act, r_rew, r_term,
      r_steps;

  // adjacency: grid cells seen so far, their symmetric k-step adjacency, pending trajectories
  std::map<std::vector<int64_t>, int> cell_index;
  std::vector<float> cell_center;  // cells x gd (world units)
  std::vector<uint8_t> adj;        // max_cells x max_cells
  std::vector<float> pending;      // achieved goals of pending trajectories, concatenated
  std::vector<float> pending_len;  // their lengths
  long long pending_states = 0;
  // scratch of the off-policy correction (B x candidates x k rows), reused between updates
  std::vector<float> corr_obs, corr_goal, corr_act;

  Impl(const EnvSpec& sp, const HRACSettings& st, uint64_t seed) : spec(sp), s(st) {
    od = spec.obs_dim;
    gd = spec.goal_dim;
    ad = spec.act_dim;
    k = s.k;
    torch::manual_seed(derive_seed(seed, "hrac/networks"));
    scale.assign(gd, s.scale);
    for (int i = 2; i < gd; ++i) scale[i] = s.scale_extra;
    scale_t = to_tensor(scale.data(), 1, gd);
    spec_normalizers(spec, &goal_center, &goal_half, &obs_offset, &obs_scale);
    // torch's generator draws in this order: actor, actor_t, the critics, then psi
    ac.actor = make_mlp(od + gd, s.hidden, gd);
    ac.actor_t = make_mlp(od + gd, s.hidden, gd);
    ac.make_critics(od + 2 * gd, s.hidden);
    hard_update(*ac.actor_t, *ac.actor);
    psi = make_mlp(gd, {s.adj_hidden, s.adj_hidden, s.adj_hidden}, s.adj_embedding);
    ac.make_optimizers(s.actor_lr, s.critic_lr, s.critic_weight_decay);
    psi_opt = std::make_unique<FusedAdam>(psi->parameters(), adam_settings(s.adj_lr));
    cap = std::max<long long>(1, s.buffer);
    adj.assign(static_cast<size_t>(s.adj_max_cells) * s.adj_max_cells, 0);
  }

  torch::Tensor norm_obs(const torch::Tensor& o) const { return (o - obs_offset) / obs_scale; }
  torch::Tensor norm_goal(const torch::Tensor& g) const { return (g - goal_center) / goal_half; }
  // relative subgoal in world units from normalized obs and goal
  torch::Tensor pi(torch::nn::Sequential& net, const torch::Tensor& on, const torch::Tensor& gn) {
    return torch::tanh(net->forward(torch::cat({on, gn}, 1))) * scale_t;
  }
  torch::Tensor critic_in(const torch::Tensor& on, const torch::Tensor& gn,
                          const torch::Tensor& sg) const {
    return torch::cat({on, gn, sg / scale_t}, 1);
  }
  long long size() const { return std::min(added, cap); }

  void grow_replay() {
    // the ring's arrays grow with use, so a short run does not pay for the whole capacity
    const size_t n = static_cast<size_t>(size());
    auto fit = [&](std::vector<float>& v, size_t per) {
      if (v.size() < n * per)
        v.resize(std::min<size_t>(std::max(n * per, 2 * v.size()), static_cast<size_t>(cap) * per));
    };
    fit(r_obs0, od);
    fit(r_goal, gd);
    fit(r_sg, gd);
    fit(r_ag0, gd);
    fit(r_agend, gd);
    fit(r_obsend, od);
    fit(r_obs, static_cast<size_t>(k) * od);
    fit(r_act, static_cast<size_t>(k) * ad);
    fit(r_rew, 1);
    fit(r_term, 1);
    fit(r_steps, 1);
  }

  int cell_of(const float* g, bool create) {
    std::vector<int64_t> key(gd);
    for (int i = 0; i < gd; ++i) key[i] = std::llround(g[i] / s.adj_cell);
    auto it = cell_index.find(key);
    if (it != cell_index.end()) return it->second;
    if (!create || static_cast<int>(cell_index.size()) >= s.adj_max_cells) return -1;
    int id = static_cast<int>(cell_index.size());
    cell_index.emplace(key, id);
    for (int i = 0; i < gd; ++i) cell_center.push_back(static_cast<float>(key[i] * s.adj_cell));
    adj[static_cast<size_t>(id) * s.adj_max_cells + id] = 1;
    return id;
  }

  torch::Tensor embed(const torch::Tensor& g_world) { return psi->forward(norm_goal(g_world)); }
};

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

Vec HRACManager::propose(const double* obs, const double* goal, Rng* explore) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto sg =
      m.pi(m.ac.actor, m.norm_obs(to_tensor(obs, 1, m.od)), m.norm_goal(to_tensor(goal, 1, m.gd)))
          .contiguous();
  Vec out(sg.data_ptr<float>(), sg.data_ptr<float>() + m.gd);
  if (explore)
    for (int i = 0; i < m.gd; ++i)
      out[i] = std::clamp(out[i] + m.s.explore_noise * explore->normal(), -m.scale[i], m.scale[i]);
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

namespace {
torch::Tensor i64(long long v) { return torch::tensor(static_cast<int64_t>(v)); }
}  // namespace

std::string HRACManager::save() const { return archive(false); }
std::string HRACManager::save_policy() const { return archive(true); }

std::string HRACManager::archive(bool policy_only) const {
  Impl& m = *impl_;
  torch::serialize::OutputArchive ar;
  if (policy_only) ar.write("policy_only", i64(1));
  save_actor_critic(ar, m.ac, policy_only);
  save_module(ar, "psi", *m.psi);
  ar.write("updates", i64(m.updates));
  ar.write("adjacency_trainings", i64(m.adjacency_trainings));
  ar.write("losses", torch::tensor(std::vector<double>{m.last_actor_loss, m.last_adj_loss,
                                                       m.last_adjacency_loss},
                                   torch::kFloat64));
  if (!policy_only) {
    save_opt(ar, "psi_opt", *m.psi_opt);
    // the replay, the pending adjacency states and the adjacency cells: what training goes on from
    ar.write("added", i64(m.added));
    ar.write("pending_states", i64(m.pending_states));
    // only the filled part of the ring is written
    const size_t n = static_cast<size_t>(m.size());
    auto prefix = [&](const std::vector<float>& v, size_t per) {
      return std::vector<float>(v.begin(), v.begin() + n * per);
    };
    put_vec(ar, "r_obs0", prefix(m.r_obs0, m.od));
    put_vec(ar, "r_goal", prefix(m.r_goal, m.gd));
    put_vec(ar, "r_sg", prefix(m.r_sg, m.gd));
    put_vec(ar, "r_ag0", prefix(m.r_ag0, m.gd));
    put_vec(ar, "r_agend", prefix(m.r_agend, m.gd));
    put_vec(ar, "r_obsend", prefix(m.r_obsend, m.od));
    put_vec(ar, "r_obs", prefix(m.r_obs, static_cast<size_t>(m.k) * m.od));
    put_vec(ar, "r_act", prefix(m.r_act, static_cast<size_t>(m.k) * m.ad));
    put_vec(ar, "r_rew", prefix(m.r_rew, 1));
    put_vec(ar, "r_term", prefix(m.r_term, 1));
    put_vec(ar, "r_steps", prefix(m.r_steps, 1));
    put_vec(ar, "cell_center", m.cell_center);
    put_vec(ar, "pending", m.pending);
    put_vec(ar, "pending_len", m.pending_len);
    const int cells = static_cast<int>(m.cell_index.size());
    std::vector<float> adj_rows;
    for (int i = 0; i < cells; ++i)
      for (int j = 0; j < cells; ++j)
        adj_rows.push_back(m.adj[static_cast<size_t>(i) * m.s.adj_max_cells + j]);
    put_vec(ar, "adj", adj_rows);
  }
  return archive_bytes(ar);
}

void HRACManager::load(const std::string& bytes, const std::string& source) {
  Impl& m = *impl_;
  read_archive(bytes, source, "HRAC manager state", [&](torch::serialize::InputArchive& ar) {
    torch::Tensor po;
    const bool policy_only = ar.try_read("policy_only", po);
    // the targets equal the networks after a policy-only archive, and the optimizers start
    // fresh; the replay stays empty: a manager that proposes subgoals for evaluation
    load_actor_critic(ar, m.ac, policy_only);
    load_module(ar, "psi", *m.psi);
    auto read_int = [&](const std::string& key) {
      torch::Tensor v;  // a fresh tensor each time: reading into a defined one keeps its dtype
      ar.read(key, v);
      return static_cast<long long>(v.item<int64_t>());
    };
    m.updates = read_int("updates");
    m.adjacency_trainings = read_int("adjacency_trainings");
    torch::Tensor losses;
    ar.read("losses", losses);
    losses = losses.to(torch::kFloat64).contiguous();
    if (losses.numel() != 3)
      throw c10::Error({__func__, __FILE__, __LINE__}, "losses has another size");
    m.last_actor_loss = losses.data_ptr<double>()[0];
    m.last_adj_loss = losses.data_ptr<double>()[1];
    m.last_adjacency_loss = losses.data_ptr<double>()[2];
    if (policy_only) return;
    load_opt(ar, "psi_opt", *m.psi_opt);
    m.added = read_int("added");
    m.pending_states = read_int("pending_states");
    const size_t n = static_cast<size_t>(m.size());
    auto fill = [&](const std::string& key, std::vector<float>* v, size_t per) {
      std::vector<float> tmp(n * per);
      get_vec(ar, key, &tmp);
      v->assign(std::max(v->size(), n * per), 0.f);
      std::copy(tmp.begin(), tmp.end(), v->begin());
    };
    fill("r_obs0", &m.r_obs0, m.od);
    fill("r_goal", &m.r_goal, m.gd);
    fill("r_sg", &m.r_sg, m.gd);
    fill("r_ag0", &m.r_ag0, m.gd);
    fill("r_agend", &m.r_agend, m.gd);
    fill("r_obsend", &m.r_obsend, m.od);
    fill("r_obs", &m.r_obs, static_cast<size_t>(m.k) * m.od);
    fill("r_act", &m.r_act, static_cast<size_t>(m.k) * m.ad);
    fill("r_rew", &m.r_rew, 1);
    fill("r_term", &m.r_term, 1);
    fill("r_steps", &m.r_steps, 1);
    auto read_all = [&](const std::string& key) {
      torch::Tensor v;
      ar.read(key, v);
      v = v.contiguous();
      return std::vector<float>(v.data_ptr<float>(), v.data_ptr<float>() + v.numel());
    };
    std::vector<float> centers = read_all("cell_center");
    m.pending = read_all("pending");
    m.pending_len = read_all("pending_len");
    std::vector<float> adj_rows = read_all("adj");
    const int cells = static_cast<int>(centers.size() / std::max(m.gd, 1));
    if (cells > m.s.adj_max_cells || adj_rows.size() != static_cast<size_t>(cells) * cells)
      throw c10::Error({__func__, __FILE__, __LINE__}, "adjacency matrix has another size");
    m.cell_index.clear();
    m.cell_center.clear();
    std::fill(m.adj.begin(), m.adj.end(), 0);
    for (int c = 0; c < cells; ++c) m.cell_of(&centers[static_cast<size_t>(c) * m.gd], true);
    for (int i = 0; i < cells; ++i)
      for (int j = 0; j < cells; ++j)
        m.adj[static_cast<size_t>(i) * m.s.adj_max_cells + j] =
            adj_rows[static_cast<size_t>(i) * cells + j] > 0.5f;
  });
}

}  // namespace dgrl
