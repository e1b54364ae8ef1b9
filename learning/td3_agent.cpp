#include "learning/td3_agent.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/error.h"
#include "learning/adam.h"
#include "learning/goal_autoencoder.h"
#include "learning/nets.h"

namespace dgrl {

struct TD3Agent::Impl {
  EnvSpec spec;
  LowLevelSettings s;
  int od, gd, ad, feat;
  torch::Tensor goal_center, goal_half;  // 1 x gd: goal normalization from the spec's bounds
  torch::Tensor obs_offset, obs_scale;   // 1 x od
  torch::Tensor obs_mask;  // 1 x od: 0 on the achieved goal's x, y (relative_goal), else 1
  std::unique_ptr<GoalAutoencoder> ae;  // the goal encoder, quantizer and decoder
  torch::nn::Sequential actor{nullptr}, actor_t{nullptr};
  torch::nn::Sequential q1{nullptr}, q2{nullptr}, q1_t{nullptr}, q2_t{nullptr};
  std::unique_ptr<FusedAdam> actor_opt, critic_opt;
  long long updates = 0;
  double last_actor_loss = 0;

  Impl(const EnvSpec& sp, const LowLevelSettings& st, uint64_t seed) : spec(sp), s(st) {
    od = spec.obs_dim;
    gd = spec.goal_dim;
    ad = spec.act_dim;
    const int zdim = s.vq.groups * s.vq.group_dim;
    feat = s.bottleneck && !s.relative_goal ? zdim : gd;
    // Networks are initialised from their own stream; nothing after construction draws from
    // torch's generator (noise comes from dgrl::Rng), so a checkpoint need not save it.
    torch::manual_seed(derive_seed(seed, "networks"));
    spec_normalizers(spec, &goal_center, &goal_half, &obs_offset, &obs_scale);
    obs_mask = relative_obs_mask(spec, s.relative_goal);
    ae = std::make_unique<GoalAutoencoder>(gd, s.vq);
    actor = make_mlp(od + feat, s.td3.hidden, ad);
    actor_t = make_mlp(od + feat, s.td3.hidden, ad);
    q1 = make_mlp(od + feat + ad, s.td3.hidden, 1);
    q2 = make_mlp(od + feat + ad, s.td3.hidden, 1);
    q1_t = make_mlp(od + feat + ad, s.td3.hidden, 1);
    q2_t = make_mlp(od + feat + ad, s.td3.hidden, 1);
    hard_update(*actor_t, *actor);
    hard_update(*q1_t, *q1);
    hard_update(*q2_t, *q2);
    actor_opt = std::make_unique<FusedAdam>(actor->parameters(), adam_settings(s.td3.actor_lr));
    std::vector<torch::Tensor> cp = q1->parameters();
    for (auto& p : q2->parameters()) cp.push_back(p);
    critic_opt = std::make_unique<FusedAdam>(
        cp, adam_settings(s.td3.critic_lr, s.td3.critic_weight_decay));
  }

  torch::Tensor norm_goal(const torch::Tensor& g) const { return (g - goal_center) / goal_half; }
  // The policy's view of raw observations: normalized, and with relative_goal without the
  // achieved goal (which then enters only through the relative goal).
  torch::Tensor norm_obs(const torch::Tensor& o) const {
    auto n = (o - obs_offset) / obs_scale;
    return s.relative_goal ? n * obs_mask : n;
  }

  // The policy's goal input from a goal's normalized form gn and its quantized embedding zq
  // (defined with the bottleneck), for raw observations o_raw: zq or gn, or with relative_goal
  // the goal (the code's decoded prototype with the bottleneck) minus the achieved goal in
  // world units, as HRAC's controller sees its subgoal.
  torch::Tensor goal_input(const torch::Tensor& gn, const torch::Tensor& zq,
                           const torch::Tensor& o_raw) {
    if (!s.relative_goal) return s.bottleneck ? zq : gn;
    return goal_world(gn, zq) - achieved(o_raw);
  }
  // relative_goal's target in world units: the code's decoded prototype, or the goal itself
  torch::Tensor goal_world(const torch::Tensor& gn, const torch::Tensor& zq) {
    return (s.bottleneck ? ae->decoder->forward(zq) : gn) * goal_half + goal_center;
  }
  torch::Tensor achieved(const torch::Tensor& o_raw) const {
    return o_raw.narrow(1, spec.achieved_in_obs, gd);
  }

  // goal inputs of raw goals for raw observations (no EMA update)
  torch::Tensor goal_features(const torch::Tensor& g_raw, const torch::Tensor& o_raw) {
    return seen_from(goal_part(g_raw), o_raw);
  }
  // goal_features in two steps: what depends on the goal alone (zq, gn, or relative_goal's
  // target in world units), then the observation's share (relative_goal: minus the achieved goal)
  torch::Tensor goal_part(const torch::Tensor& g_raw) {
    auto gn = norm_goal(g_raw);
    torch::Tensor zq;
    if (s.bottleneck) zq = ae->quantize(gn);
    if (!s.relative_goal) return s.bottleneck ? zq : gn;
    return goal_world(gn, zq);
  }
  torch::Tensor seen_from(const torch::Tensor& part, const torch::Tensor& o_raw) const {
    return s.relative_goal ? part - achieved(o_raw) : part;
  }

  torch::Tensor critic_in(const torch::Tensor& o, const torch::Tensor& f, const torch::Tensor& a) {
    return torch::cat({o, f, a}, 1);
  }
};

namespace {

void zero_all(FusedAdam& a, FusedAdam& b) {
  a.zero_grad();
  b.zero_grad();
}

}  // namespace

TD3Agent::TD3Agent(const EnvSpec& spec, const LowLevelSettings& settings, uint64_t seed)
    : impl_(std::make_unique<Impl>(spec, settings, seed)) {}
TD3Agent::~TD3Agent() = default;

const LowLevelSettings& TD3Agent::settings() const { return impl_->s; }
long long TD3Agent::updates() const { return impl_->updates; }

void TD3Agent::act(const double* obs, const Subgoal& subgoal, double* action) const {
  // One row, every env step: plain loops over the networks' weights (mlp_row, nearest_row), the
  // same steps as act_batch's tensor ops, without their per-op dispatch.
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  const int od = m.od, gd = m.gd, zdim = m.s.vq.groups * m.s.vq.group_dim;
  const float* off = m.obs_offset.data_ptr<float>();
  const float* sc = m.obs_scale.data_ptr<float>();
  const float* mask = m.obs_mask.data_ptr<float>();
  const float* gc = m.goal_center.data_ptr<float>();
  const float* gh = m.goal_half.data_ptr<float>();
  std::vector<float> in(static_cast<size_t>(od + m.feat));
  for (int i = 0; i < od; ++i) {
    float v = (static_cast<float>(obs[i]) - off[i]) / sc[i];
    in[i] = m.s.relative_goal ? v * mask[i] : v;
  }
  float* f = in.data() + od;
  // the goal part: z_q (a code's codewords, or a raw goal's straight-through quantization), the
  // normalized goal, or with relative_goal the target in world units
  std::vector<float> zq, gn(static_cast<size_t>(gd)), world;
  const bool code = subgoal.is_code && m.s.bottleneck;
  if (!code)
    for (int k = 0; k < gd; ++k) gn[k] = (static_cast<float>(subgoal.goal[k]) - gc[k]) / gh[k];
  if (m.s.bottleneck) {
    zq.resize(static_cast<size_t>(zdim));
    if (code) {
      const float* emb = m.ae->vq->embedding.data_ptr<float>();
      const int L = m.ae->vq->codes(), d = m.ae->vq->group_dim();
      if (static_cast<int>(subgoal.code.size()) != m.s.vq.groups)
        throw Error("TD3Agent::act: a code tuple of " + std::to_string(subgoal.code.size()) +
                    " codes for " + std::to_string(m.s.vq.groups) + " groups");
      for (int g = 0; g < m.s.vq.groups; ++g) {
        const int c = subgoal.code[g];
        if (c < 0 || c >= L)
          throw Error("TD3Agent::act: code " + std::to_string(c) + " of group " +
                      std::to_string(g) + " is not in 0.." + std::to_string(L - 1));
        std::copy_n(emb + (static_cast<size_t>(g) * L + c) * d, d,
                    zq.data() + static_cast<size_t>(g) * d);
      }
    } else {
      std::vector<float> z;
      std::vector<int64_t> idx(static_cast<size_t>(m.s.vq.groups));
      mlp_row(m.ae->encoder, gn.data(), &z);
      m.ae->vq->nearest_row(z.data(), idx.data(), zq.data());
    }
  }
  if (!m.s.relative_goal) {
    std::copy_n(m.s.bottleneck ? zq.data() : gn.data(), m.feat, f);
  } else {
    if (m.s.bottleneck) mlp_row(m.ae->decoder, zq.data(), &world);
    const float* w = m.s.bottleneck ? world.data() : gn.data();
    const int at = m.spec.achieved_in_obs;
    for (int k = 0; k < gd; ++k) f[k] = (w[k] * gh[k] + gc[k]) - static_cast<float>(obs[at + k]);
  }
  std::vector<float> a;
  mlp_row(m.actor, in.data(), &a);
  for (int k = 0; k < m.ad; ++k) action[k] = std::tanh(a[k]);
}

void TD3Agent::act_batch(const float* obs, const float* goals, int n, float* actions) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  const size_t gd = static_cast<size_t>(m.gd);
  // A row that repeats the previous row's goal shares its goal part. HRAC's correction asks for
  // each candidate subgoal over k steps, and the encoder, quantizer and decoder on every row took
  // a quarter of the correction's time (agents_cost.md, 2026-12-17).
  std::vector<int64_t> run_of(static_cast<size_t>(n));  // which run of equal goals a row is in
  std::vector<float> run_goal;                          // each run's goal
  for (int i = 0; i < n; ++i) {
    const float* g = goals + static_cast<size_t>(i) * gd;
    if (i == 0 || std::memcmp(g, g - gd, gd * sizeof(float)) != 0)
      run_goal.insert(run_goal.end(), g, g + gd);
    run_of[static_cast<size_t>(i)] = static_cast<int64_t>(run_goal.size() / gd) - 1;
  }
  // In chunks whose activations stay in cache: HRAC's correction asks for ~15k rows at once.
  constexpr int kChunk = 1024;
  for (int lo = 0; lo < n; lo += kChunk) {
    const int c = std::min(kChunk, n - lo);
    auto o_raw =
        torch::from_blob(const_cast<float*>(obs + static_cast<size_t>(lo) * m.od), {c, m.od});
    auto o = m.norm_obs(o_raw);
    const int64_t r0 = run_of[static_cast<size_t>(lo)];
    const int64_t runs = run_of[static_cast<size_t>(lo + c - 1)] - r0 + 1;
    auto part = m.goal_part(torch::from_blob(&run_goal[static_cast<size_t>(r0) * gd],
                                             {runs, static_cast<int64_t>(gd)}));
    auto rows = torch::from_blob(&run_of[static_cast<size_t>(lo)], {c}, torch::kLong) - r0;
    auto f = m.seen_from(part.index_select(0, rows), o_raw);
    auto a = torch::tanh(m.actor->forward(torch::cat({o, f}, 1))).contiguous();
    std::copy(a.data_ptr<float>(), a.data_ptr<float>() + static_cast<size_t>(c) * m.ad,
              actions + static_cast<size_t>(lo) * m.ad);
  }
}

void TD3Agent::distance_batch(const float* obs, const float* goals, int n, float* out) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = torch::from_blob(const_cast<float*>(obs), {n, m.od}).clone();
  auto o = m.norm_obs(o_raw);
  auto f = m.goal_features(torch::from_blob(const_cast<float*>(goals), {n, m.gd}).clone(), o_raw);
  auto a = torch::tanh(m.actor->forward(torch::cat({o, f}, 1)));
  auto in = m.critic_in(o, f, a);
  auto v = torch::min(m.q1->forward(in), m.q2->forward(in)).view({n}).contiguous();
  const double g = m.s.td3.gamma;
  const float* p = v.data_ptr<float>();
  for (int i = 0; i < n; ++i)
    out[i] = static_cast<float>(value_to_steps(p[i], g, m.spec.sparse_reward));
}

void TD3Agent::encode_batch(const double* goals, int n, std::vector<CodeTuple>* out) const {
  Impl& m = *impl_;
  m.ae->encode(m.goal_center, m.goal_half, goals, n, out);
}

Vec TD3Agent::decode(const CodeTuple& code) const {
  Impl& m = *impl_;
  return m.ae->decode(m.goal_center, m.goal_half, code);
}

UpdateStats TD3Agent::update(const Batch& batch, Rng& rng) {
  Impl& m = *impl_;
  const TD3Settings& t = m.s.td3;
  const int n = batch.n;
  UpdateStats st;
  auto obs_raw = to_tensor(batch.obs, n, m.od), next_obs_raw = to_tensor(batch.next_obs, n, m.od);
  auto obs = m.norm_obs(obs_raw);
  auto next_obs = m.norm_obs(next_obs_raw);
  auto act = to_tensor(batch.action, n, m.ad);
  auto rew = to_tensor(batch.reward, n, 1);
  auto gn = m.norm_goal(to_tensor(batch.goal, n, m.gd));
  // Inputs are checked before anything (EMA codebooks included) changes state.
  if (!all_finite(obs) || !all_finite(next_obs) || !all_finite(act) || !all_finite(rew) ||
      !all_finite(gn)) {
    st.nonfinite = "batch input (observation, action, reward or goal)";
    return st;
  }

  // Quantizer: autoencoder on this batch's goals, with the EMA codebook step.
  const bool train_vq = m.s.train_quantizer || m.s.bottleneck;
  GoalAutoencoder::Pass ap;  // its EMA step waits until the losses are known finite
  if (train_vq && !m.ae->forward(gn, rng, &ap)) {
    st.nonfinite = "goal encoder output";
    return st;
  }
  const VQOutput& q = ap.q;
  // The goal input at obs, and at next_obs for the TD target: they differ with relative_goal,
  // where the goal is seen from each state (HIRO's goal transition g' = s + g - s').
  torch::Tensor feat, feat_next_d;
  if (m.s.relative_goal) {
    torch::Tensor zq;
    if (m.s.bottleneck) zq = q.z_q.detach();
    {
      // the decoder learns from the reconstruction loss only
      torch::NoGradGuard no_grad;
      auto target = m.goal_world(gn, zq);  // decoded once, seen from both states
      feat = target - m.achieved(obs_raw);
      feat_next_d = target - m.achieved(next_obs_raw);
    }
  } else {
    if (m.s.bottleneck)
      feat = m.s.vq.critic_grad ? q.z_q : q.z_q.detach();
    else
      feat = gn;
    feat_next_d = feat.detach();
  }
  auto feat_d = feat.detach();

  // TD target with clipped target policy smoothing; the noise comes from rng for reproducibility.
  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    std::vector<float> noise(static_cast<size_t>(n) * m.ad);
    for (auto& v : noise) {
      double e = rng.normal() * t.target_noise;
      v = static_cast<float>(std::clamp(e, -t.target_noise_clip, t.target_noise_clip));
    }
    auto na = (torch::tanh(m.actor_t->forward(torch::cat({next_obs, feat_next_d}, 1))) +
               to_tensor(noise, n, m.ad))
                  .clamp(-1.0, 1.0);
    auto in = m.critic_in(next_obs, feat_next_d, na);
    auto qt = torch::min(m.q1_t->forward(in), m.q2_t->forward(in));
    y = rew + t.gamma * qt;
    if (t.clip_target && m.spec.sparse_reward) y = y.clamp(-1.0 / (1.0 - t.gamma), 0.0);
  }
  auto in = m.critic_in(obs, feat, act);
  auto c1 = m.q1->forward(in);
  auto c2 = m.q2->forward(in);
  // HRAC's controller regresses with SmoothL1 (beta 1), which bounds the gradient of large TD
  // errors; plain TD3 with MSE
  auto critic_loss = t.critic_loss == "huber"
                         ? torch::smooth_l1_loss(c1, y) + torch::smooth_l1_loss(c2, y)
                         : torch::mse_loss(c1, y) + torch::mse_loss(c2, y);

  // A non-finite loss or gradient skips the optimizer steps, so the networks keep their last
  // finite values and the caller decides (stop or roll back) with the state still usable.
  if (!all_finite(critic_loss)) st.nonfinite = "critic loss";
  if (train_vq && st.nonfinite.empty() && !all_finite(ap.loss))
    st.nonfinite = "quantizer loss (reconstruction + commitment)";
  if (!st.nonfinite.empty()) return st;
  zero_all(*m.critic_opt, *m.ae->opt);
  if (train_vq)
    (critic_loss + ap.loss).backward();
  else
    critic_loss.backward();
  if (!m.critic_opt->grads_finite()) st.nonfinite = "critic gradient";
  if (train_vq && st.nonfinite.empty() && !m.ae->opt->grads_finite())
    st.nonfinite = "quantizer gradient";
  if (!st.nonfinite.empty()) {
    zero_all(*m.critic_opt, *m.ae->opt);
    return st;
  }
  if (train_vq) m.ae->step(ap);
  m.critic_opt->step();
  ++m.updates;

  if (m.updates % t.policy_delay == 0) {
    torch::Tensor actor_loss;
    {
      FrozenParams critic_fixed(*m.q1);  // the actor's loss reaches q1's weights for nothing
      auto a = torch::tanh(m.actor->forward(torch::cat({obs, feat_d}, 1)));
      actor_loss =
          -m.q1->forward(m.critic_in(obs, feat_d, a)).mean() + t.action_l2 * a.pow(2).mean();
      m.actor_opt->zero_grad();
      actor_loss.backward();
    }
    if (!all_finite(actor_loss) || !m.actor_opt->grads_finite()) {
      m.actor_opt->zero_grad();
      st.nonfinite = all_finite(actor_loss) ? "actor gradient" : "actor loss";
      return st;
    }
    m.actor_opt->step();
    m.last_actor_loss = actor_loss.item<double>();
    soft_update(*m.actor_t, *m.actor, t.tau);
    soft_update(*m.q1_t, *m.q1, t.tau);
    soft_update(*m.q2_t, *m.q2, t.tau);
  }
  if (train_vq && m.s.vq.restart_interval > 0 && m.updates % m.s.vq.restart_interval == 0)
    st.restarted_codes = m.ae->restart_dead(ap, rng);

  st.critic_loss = critic_loss.item<double>();
  st.actor_loss = m.last_actor_loss;
  st.q_mean = c1.mean().item<double>();
  if (train_vq) {
    st.vq_commit = q.loss.item<double>();
    st.vq_recon = ap.recon.item<double>();
  }
  return st;
}

VQStats TD3Agent::vq_stats() const { return impl_->ae->stats(); }

// policy_only: what acting and the planner's distances need (see LowLevelAgent::save_policy)
std::string TD3Agent::archive(bool policy_only) const {
  const Impl& m = *impl_;
  torch::serialize::OutputArchive ar;
  if (policy_only) ar.write("policy_only", torch::tensor(int64_t{1}));
  save_relative_tag(ar, m.s.relative_goal);
  m.ae->save(ar);
  save_actor_critic(ar, m, policy_only);
  if (!policy_only) save_opt(ar, "ae_opt", *m.ae->opt);
  ar.write("updates", torch::tensor(static_cast<int64_t>(m.updates)));
  ar.write("last_actor_loss", torch::tensor(m.last_actor_loss, torch::kFloat64));
  return archive_bytes(ar);
}

std::string TD3Agent::save() const { return archive(false); }
std::string TD3Agent::save_policy() const { return archive(true); }

void TD3Agent::load(const std::string& bytes, const std::string& source) {
  Impl& m = *impl_;
  read_archive(bytes, source, "learner state", [&](torch::serialize::InputArchive& ar) {
    torch::Tensor tag;
    const bool policy_only = ar.try_read("policy_only", tag);
    check_relative_tag(ar, m.s.relative_goal, source);
    m.ae->load(ar);
    load_actor_critic(ar, m, policy_only);
    if (!policy_only) load_opt(ar, "ae_opt", *m.ae->opt);
    torch::Tensor u, l;
    ar.read("updates", u);
    ar.read("last_actor_loss", l);
    m.updates = u.item<int64_t>();
    m.last_actor_loss = l.item<double>();
  });
}

}  // namespace dgrl
