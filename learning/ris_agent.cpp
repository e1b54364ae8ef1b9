#include "learning/ris_agent.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "learning/adam.h"
#include "learning/goal_autoencoder.h"
#include "learning/nets.h"

namespace dgrl {

namespace {

constexpr double kLogStdMin = -20, kLogStdMax = 2;  // actor log-std and pi_H log-scale clip
constexpr double kLog2Pi = 1.8378770664093453;      // log(2 pi)
constexpr double kLog2 = 0.6931471805599453;

// sum over the last dim of log N(u; mean, exp(log_std)^2), keeping that dim (n x 1)
torch::Tensor normal_log_prob(const torch::Tensor& u, const torch::Tensor& mean,
                              const torch::Tensor& log_std) {
  auto z = (u - mean) * torch::exp(-log_std);
  return (-0.5 * z.pow(2) - log_std - 0.5 * kLog2Pi).sum(-1, true);
}

// sum of log(1 - tanh(u)^2), the tanh squashing's log-Jacobian, in a form that stays finite for
// large |u| (as SAC's reference code): log(1 - tanh^2 u) = 2 (log 2 - u - softplus(-2u))
torch::Tensor tanh_log_det(const torch::Tensor& u) {
  return (2.0 * (kLog2 - u - torch::softplus(-2.0 * u))).sum(-1, true);
}

// sum over the last dim of log Laplace(x; mu, exp(log_b))
torch::Tensor laplace_log_prob(const torch::Tensor& x, const torch::Tensor& mu,
                               const torch::Tensor& log_b) {
  return (-(x - mu).abs() * torch::exp(-log_b) - log_b - kLog2).sum(-1, true);
}

// k standard normals from rng: all sampling noise comes from dgrl::Rng so that runs and resumed
// runs are reproducible without saving torch's generator
std::vector<float> normals(Rng& rng, size_t k) {
  std::vector<float> v(k);
  for (auto& x : v) x = static_cast<float>(rng.normal());
  return v;
}

void freeze(torch::nn::Module& m) {
  for (auto& p : m.parameters()) p.set_requires_grad(false);
}

struct Gaussian {
  torch::Tensor mean, log_std;  // pre-tanh, n x act_dim
};

}  // namespace

struct RISAgent::Impl {
  EnvSpec spec;
  LowLevelSettings s;
  bool ris = false;  // algo "ris" (else "sac")
  int od, gd, ad, feat;
  torch::Tensor goal_center, goal_half;  // 1 x gd: goal normalization from the spec's bounds
  torch::Tensor obs_offset, obs_scale;   // 1 x od
  torch::Tensor obs_mask;  // 1 x od: 0 on the achieved goal's x, y (relative_goal), else 1
  std::unique_ptr<GoalAutoencoder> ae;  // the goal encoder, quantizer and decoder
  // actor: obs + goal features -> mean and log-std of the pre-tanh Gaussian (2 * act_dim)
  torch::nn::Sequential actor{nullptr};
  torch::nn::Sequential actor_t{nullptr};  // ris: the prior policy's network (Polyak target)
  torch::nn::Sequential q1{nullptr}, q2{nullptr}, q1_t{nullptr}, q2_t{nullptr};
  // ris: pi_H, normalized obs + normalized goal -> mean and log-scale in normalized goal space
  torch::nn::Sequential high{nullptr};
  torch::Tensor log_alpha;  // sac: log of the entropy temperature, 1 element
  std::unique_ptr<FusedAdam> actor_opt, critic_opt, alpha_opt, high_opt;
  long long updates = 0;
  double last_actor_loss = 0;
  RISStats last;

  Impl(const EnvSpec& sp, const LowLevelSettings& st, uint64_t seed) : spec(sp), s(st) {
    if (s.algo != "sac" && s.algo != "ris")
      throw Error("RISAgent: low.algo '" + s.algo + "' is not one of {sac, ris}");
    ris = s.algo == "ris";
    od = spec.obs_dim;
    gd = spec.goal_dim;
    ad = spec.act_dim;
    if (ris && std::max(0, spec.achieved_in_obs) + gd > od)
      throw Error("RISAgent: ris needs the achieved goal in the observation (obs_dim " +
                  std::to_string(od) + ", goal_dim " + std::to_string(gd) + " at " +
                  std::to_string(std::max(0, spec.achieved_in_obs)) + ")");
    const int zdim = s.vq.groups * s.vq.group_dim;
    feat = s.bottleneck && !s.relative_goal ? zdim : gd;
    // Networks are initialised from their own stream; nothing after construction draws from
    // torch's generator (noise comes from dgrl::Rng), so a checkpoint need not save it.
    torch::manual_seed(derive_seed(seed, "networks"));
    spec_normalizers(spec, &goal_center, &goal_half, &obs_offset, &obs_scale);
    obs_mask = relative_obs_mask(spec, s.relative_goal);
    ae = std::make_unique<GoalAutoencoder>(gd, s.vq);
    actor = make_mlp(od + feat, s.td3.hidden, 2 * ad);
    q1 = make_mlp(od + feat + ad, s.td3.hidden, 1);
    q2 = make_mlp(od + feat + ad, s.td3.hidden, 1);
    q1_t = make_mlp(od + feat + ad, s.td3.hidden, 1);
    q2_t = make_mlp(od + feat + ad, s.td3.hidden, 1);
    hard_update(*q1_t, *q1);
    hard_update(*q2_t, *q2);
    // Targets only move by Polyak steps; frozen, the prior policy's backward pass (which needs
    // the gradient with respect to the action only) does not fill gradients nobody reads.
    freeze(*q1_t);
    freeze(*q2_t);
    actor_opt = std::make_unique<FusedAdam>(actor->parameters(), adam_settings(s.td3.actor_lr));
    std::vector<torch::Tensor> cp = q1->parameters();
    for (auto& p : q2->parameters()) cp.push_back(p);
    critic_opt = std::make_unique<FusedAdam>(cp, adam_settings(s.td3.critic_lr));
    if (ris) {
      actor_t = make_mlp(od + feat, s.td3.hidden, 2 * ad);
      hard_update(*actor_t, *actor);
      freeze(*actor_t);
      high = make_mlp(od + gd, s.ris.high_hidden, 2 * gd);
      high_opt = std::make_unique<FusedAdam>(high->parameters(), adam_settings(s.ris.high_lr));
    } else {
      log_alpha = torch::full({1}, std::log(s.ris.sac_init_alpha), torch::kFloat32);
      log_alpha.set_requires_grad(true);
      // SAC's reference code learns the temperature at the actor's learning rate
      alpha_opt = std::make_unique<FusedAdam>(std::vector<torch::Tensor>{log_alpha},
                                              adam_settings(s.td3.actor_lr));
    }
  }

  torch::Tensor norm_goal(const torch::Tensor& g) const { return (g - goal_center) / goal_half; }
  // the whole observation, normalized: what pi_H sees (it places subgoals, so it needs x, y)
  torch::Tensor norm_obs(const torch::Tensor& o) const { return (o - obs_offset) / obs_scale; }
  // the actor's and critics' view: with relative_goal without the achieved goal's x, y, which
  // then enter only through the relative goal
  torch::Tensor view_obs(const torch::Tensor& o) const {
    return s.relative_goal ? norm_obs(o) * obs_mask : norm_obs(o);
  }
  torch::Tensor achieved(const torch::Tensor& o_raw) const {
    return o_raw.narrow(1, spec.achieved_in_obs, gd);
  }

  // The policy's goal input in two steps. goal_part: what depends on the goal alone, given its
  // quantized embedding zq (with the bottleneck) or its normalized form gn: zq or gn, or with
  // relative_goal the target in world units (the code's decoded prototype with the bottleneck).
  torch::Tensor goal_part(const torch::Tensor& gn, const torch::Tensor& zq) {
    if (!s.relative_goal) return s.bottleneck ? zq : gn;
    torch::NoGradGuard no_grad;  // the decoder learns from the reconstruction loss only
    return (s.bottleneck ? ae->decoder->forward(zq) : gn) * goal_half + goal_center;
  }
  // seen_from: the observation's share (relative_goal: minus the achieved goal, HIRO's goal
  // transition g' = s + g - s' when one target is seen from two states)
  torch::Tensor seen_from(const torch::Tensor& part, const torch::Tensor& o_raw) const {
    return s.relative_goal ? part - achieved(o_raw) : part;
  }
  // zq of normalized goals (no EMA update); undefined without the bottleneck
  torch::Tensor quantized(const torch::Tensor& gn) {
    return s.bottleneck ? ae->quantize(gn) : torch::Tensor();
  }
  // goal inputs of normalized goals gn for raw observations o_raw
  torch::Tensor goal_features(const torch::Tensor& gn, const torch::Tensor& o_raw) {
    return seen_from(goal_part(gn, quantized(gn)), o_raw);
  }

  // the policy's goal input for one subgoal at raw observation o_raw: through a code's codewords,
  // or the encoded goal
  torch::Tensor subgoal_features(const Subgoal& subgoal, const torch::Tensor& o_raw) {
    if (subgoal.is_code && s.bottleneck) {
      auto idx = torch::tensor(std::vector<int64_t>(subgoal.code.begin(), subgoal.code.end()))
                     .view({1, -1});
      return seen_from(goal_part(torch::Tensor(), ae->vq->embed(idx)), o_raw);
    }
    return goal_features(norm_goal(to_tensor(subgoal.goal.data(), 1, gd)), o_raw);
  }

  Gaussian policy(torch::nn::Sequential& net, const torch::Tensor& o, const torch::Tensor& f) {
    auto out = net->forward(torch::cat({o, f}, 1));
    return {out.slice(1, 0, ad), out.slice(1, ad, 2 * ad).clamp(kLogStdMin, kLogStdMax)};
  }

  torch::Tensor min_q(const torch::Tensor& o, const torch::Tensor& f, const torch::Tensor& a) {
    auto in = torch::cat({o, f, a}, 1);
    return torch::min(q1->forward(in), q2->forward(in));
  }

  // min(Q1, Q2) at the deterministic action tanh(mean): the state value distance_batch and the
  // subgoal costs use (RIS's value() also takes the policy's mean action)
  torch::Tensor value(const torch::Tensor& o, const torch::Tensor& f) {
    return min_q(o, f, torch::tanh(policy(actor, o, f).mean));
  }

  // pi_H(. | o, gn): mean and log-scale in normalized goal space, n x gd each
  std::pair<torch::Tensor, torch::Tensor> high_dist(const torch::Tensor& o,
                                                    const torch::Tensor& gn) {
    auto out = high->forward(torch::cat({o, gn}, 1));
    return {out.slice(1, 0, gd), out.slice(1, gd, 2 * gd).clamp(kLogStdMin, kLogStdMax)};
  }

  // features of raw goals for raw observations (for the torch-free entry points)
  torch::Tensor raw_goal_features(const float* goals, int n, const torch::Tensor& o_raw) {
    return goal_features(norm_goal(torch::from_blob(const_cast<float*>(goals), {n, gd}).clone()),
                         o_raw);
  }
};

RISAgent::RISAgent(const EnvSpec& spec, const LowLevelSettings& settings, uint64_t seed)
    : impl_(std::make_unique<Impl>(spec, settings, seed)) {}
RISAgent::~RISAgent() = default;

const LowLevelSettings& RISAgent::settings() const { return impl_->s; }
long long RISAgent::updates() const { return impl_->updates; }
bool RISAgent::wants_candidates() const { return impl_->ris; }
const RISStats& RISAgent::last_stats() const { return impl_->last; }

void RISAgent::act(const double* obs, const Subgoal& subgoal, double* action) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = to_tensor(obs, 1, m.od);
  auto a =
      torch::tanh(m.policy(m.actor, m.view_obs(o_raw), m.subgoal_features(subgoal, o_raw)).mean)
          .contiguous();
  const float* p = a.data_ptr<float>();
  for (int k = 0; k < m.ad; ++k) action[k] = p[k];
}

bool RISAgent::act_sample(const double* obs, const Subgoal& subgoal, Rng& rng,
                          double* action) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = to_tensor(obs, 1, m.od);
  Gaussian g = m.policy(m.actor, m.view_obs(o_raw), m.subgoal_features(subgoal, o_raw));
  auto mean = g.mean.contiguous(), log_std = g.log_std.contiguous();
  const float* pm = mean.data_ptr<float>();
  const float* ps = log_std.data_ptr<float>();
  // the noise comes from dgrl::Rng, so training stays reproducible from the run's seed
  for (int k = 0; k < m.ad; ++k) action[k] = std::tanh(pm[k] + std::exp(ps[k]) * rng.normal());
  return true;
}

void RISAgent::act_batch(const float* obs, const float* goals, int n, float* actions) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = torch::from_blob(const_cast<float*>(obs), {n, m.od}).clone();
  auto f = m.raw_goal_features(goals, n, o_raw);
  auto a = torch::tanh(m.policy(m.actor, m.view_obs(o_raw), f).mean).contiguous();
  std::copy(a.data_ptr<float>(), a.data_ptr<float>() + static_cast<size_t>(n) * m.ad, actions);
}

void RISAgent::distance_batch(const float* obs, const float* goals, int n, float* out) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = torch::from_blob(const_cast<float*>(obs), {n, m.od}).clone();
  auto v = m.value(m.view_obs(o_raw), m.raw_goal_features(goals, n, o_raw)).view({n}).contiguous();
  const double g = m.s.td3.gamma;
  const float* p = v.data_ptr<float>();
  for (int i = 0; i < n; ++i)
    out[i] = static_cast<float>(value_to_steps(p[i], g, m.spec.sparse_reward));
}

void RISAgent::encode_batch(const double* goals, int n, std::vector<CodeTuple>* out) const {
  Impl& m = *impl_;
  m.ae->encode(m.goal_center, m.goal_half, goals, n, out);
}

Vec RISAgent::decode(const CodeTuple& code) const {
  Impl& m = *impl_;
  return m.ae->decode(m.goal_center, m.goal_half, code);
}

Vec RISAgent::predict_subgoal(const double* obs, const double* goal) const {
  Impl& m = *impl_;
  if (!m.ris) return Vec(goal, goal + m.gd);
  torch::NoGradGuard no_grad;
  auto o = m.norm_obs(to_tensor(obs, 1, m.od));
  auto gn = m.norm_goal(to_tensor(goal, 1, m.gd));
  auto mu = (m.high_dist(o, gn).first * m.goal_half + m.goal_center).contiguous();
  const float* p = mu.data_ptr<float>();
  return Vec(p, p + m.gd);
}

UpdateStats RISAgent::update(const Batch& batch, Rng& rng) {
  Impl& m = *impl_;
  const TD3Settings& t = m.s.td3;
  const RISSettings& r = m.s.ris;
  const int n = batch.n;
  const int K = r.n_ensemble;
  UpdateStats st;
  RISStats rs;
  if (m.ris && (batch.cand_obs.size() != static_cast<size_t>(n) * m.od ||
                batch.cand_goal.size() != static_cast<size_t>(n) * m.gd))
    throw Error(
        "RISAgent (ris): the batch has no subgoal candidates (ReplayBuffer::sample_candidates)");
  auto obs_raw = to_tensor(batch.obs, n, m.od), next_obs_raw = to_tensor(batch.next_obs, n, m.od);
  auto obs = m.view_obs(obs_raw), next_obs = m.view_obs(next_obs_raw);
  auto obs_full = m.norm_obs(obs_raw);  // pi_H's view
  auto act = to_tensor(batch.action, n, m.ad);
  auto rew = to_tensor(batch.reward, n, 1);
  auto gn = m.norm_goal(to_tensor(batch.goal, n, m.gd));
  // Inputs are checked before anything (EMA codebooks included) changes state.
  if (!all_finite(obs) || !all_finite(next_obs) || !all_finite(act) || !all_finite(rew) ||
      !all_finite(gn)) {
    st.nonfinite = "batch input (observation, action, reward or goal)";
    return st;
  }
  torch::Tensor cand_obs_raw, cand_obs, cand_gn;  // ris: candidates, the policy's view
  if (m.ris) {
    cand_obs_raw = to_tensor(batch.cand_obs, n, m.od);
    cand_obs = m.view_obs(cand_obs_raw);
    cand_gn = m.norm_goal(to_tensor(batch.cand_goal, n, m.gd));
    if (!all_finite(cand_obs) || !all_finite(cand_gn)) {
      st.nonfinite = "batch input (subgoal candidate)";
      return st;
    }
  }

  // ris: K subgoals per state imagined by pi_H as it stands before this update, row i * K + k
  // (normalized goal space). They condition the prior policy, and with the bottleneck their
  // encodings' commitment joins the quantizer loss.
  torch::Tensor sub;
  if (m.ris) {
    torch::NoGradGuard no_grad;
    auto hd = m.high_dist(obs_full, gn);
    // Laplace(mu, b) = mu + b (E1 - E2) with E1, E2 ~ Exp(1) = -log(1 - U), U in [0, 1): finite
    // for every U rng can return
    std::vector<float> lap(static_cast<size_t>(n) * K * m.gd);
    for (auto& v : lap) {
      double e1 = -std::log1p(-rng.uniform());
      double e2 = -std::log1p(-rng.uniform());
      v = static_cast<float>(e1 - e2);
    }
    sub = hd.first.repeat_interleave(K, 0) +
          torch::exp(hd.second).repeat_interleave(K, 0) * to_tensor(lap, n * K, m.gd);
    if (!all_finite(sub)) {
      st.nonfinite = "high-level policy output";
      return st;
    }
  }

  // Quantizer: autoencoder on this batch's goals, with the EMA codebook step.
  const bool train_vq = m.s.train_quantizer || m.s.bottleneck;
  GoalAutoencoder::Pass ap;  // its EMA step waits until the losses are known finite
  torch::Tensor ae_loss, sub_feat;
  if (train_vq) {
    if (!m.ae->forward(gn, rng, &ap)) {
      st.nonfinite = "goal encoder output";
      return st;
    }
    ae_loss = ap.loss;
    if (m.ris && m.s.bottleneck) {
      // DGRL's Algorithm 1 with the RIS low level: rep_loss = vq_loss_state + vq_loss_goal +
      // vq_loss_subgoal on top of the autoencoder loss, i.e. the commitment of every encoding the
      // policy is conditioned on. The states' achieved goals are the candidates' (cand_goal);
      // the goals' commitment is counted again beside the autoencoder's, as in DGRL's rep_loss.
      auto qc = m.ae->vq->forward(m.ae->encoder->forward(cand_gn), false);
      auto qs = m.ae->vq->forward(m.ae->encoder->forward(sub), false);
      auto rep = qc.loss + ap.q.loss + qs.loss;
      ae_loss = ae_loss + rep;
      sub_feat = m.seen_from(m.goal_part(sub, qs.z_q.detach()), obs_raw.repeat_interleave(K, 0));
      rs.rep_commit = rep.item<double>();
    }
  }
  if (m.ris && !sub_feat.defined())
    sub_feat = m.goal_features(sub, obs_raw.repeat_interleave(K, 0)).detach();
  // The goal input at obs, and at next_obs for the TD target: they differ with relative_goal,
  // where one target is seen from each state.
  torch::Tensor feat, feat_next_d;
  if (m.s.relative_goal) {
    auto target = m.goal_part(gn, m.s.bottleneck ? ap.q.z_q.detach() : torch::Tensor());
    feat = m.seen_from(target, obs_raw);
    feat_next_d = m.seen_from(target, next_obs_raw);
  } else {
    if (m.s.bottleneck)
      feat = m.s.vq.critic_grad ? ap.q.z_q : ap.q.z_q.detach();
    else
      feat = gn;
    feat_next_d = feat.detach();
  }
  auto feat_d = feat.detach();

  // sac: the temperature as it stands before this update's alpha step; ris: the KL weight
  const double alpha = m.ris ? r.alpha : std::exp(m.log_alpha.item<double>());
  rs.alpha = alpha;

  // TD target: r + gamma * (min Q_t(s', a') [- alpha log pi(a' | s')]), a' ~ pi(s')
  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    Gaussian np = m.policy(m.actor, next_obs, feat_next_d);
    auto u = np.mean + torch::exp(np.log_std) *
                           to_tensor(normals(rng, static_cast<size_t>(n) * m.ad), n, m.ad);
    auto na = torch::tanh(u);
    auto in = torch::cat({next_obs, feat_next_d, na}, 1);
    auto qt = torch::min(m.q1_t->forward(in), m.q2_t->forward(in));
    if (!m.ris) qt = qt - alpha * (normal_log_prob(u, np.mean, np.log_std) - tanh_log_det(u));
    y = rew + t.gamma * qt;
    if (t.clip_target && m.spec.sparse_reward) y = y.clamp(-1.0 / (1.0 - t.gamma), 0.0);
  }
  auto cin = torch::cat({obs, feat, act}, 1);
  auto c1 = m.q1->forward(cin);
  auto c2 = m.q2->forward(cin);
  auto critic_loss = torch::mse_loss(c1, y) + torch::mse_loss(c2, y);

  // A non-finite loss or gradient skips the optimizer steps, so the networks keep their last
  // finite values and the caller decides (stop or roll back) with the state still usable.
  if (!all_finite(critic_loss)) st.nonfinite = "critic loss";
  if (train_vq && st.nonfinite.empty() && !all_finite(ae_loss))
    st.nonfinite = "quantizer loss (reconstruction + commitment)";
  if (!st.nonfinite.empty()) return st;
  m.critic_opt->zero_grad();
  m.ae->opt->zero_grad();
  if (train_vq)
    (critic_loss + ae_loss).backward();
  else
    critic_loss.backward();
  if (!m.critic_opt->grads_finite()) st.nonfinite = "critic gradient";
  if (train_vq && st.nonfinite.empty() && !m.ae->opt->grads_finite())
    st.nonfinite = "quantizer gradient";
  if (!st.nonfinite.empty()) {
    m.critic_opt->zero_grad();
    m.ae->opt->zero_grad();
    return st;
  }
  if (train_vq) m.ae->step(ap);
  m.critic_opt->step();
  ++m.updates;

  // Actor, every update (SAC and RIS have no policy delay), on a reparameterized a ~ pi(s, g).
  torch::Tensor logp;
  {
    // the actor's loss passes through the critics; their weight gradients would be thrown away
    FrozenParams q1_fixed(*m.q1), q2_fixed(*m.q2);
    Gaussian p = m.policy(m.actor, obs, feat_d);
    auto u = p.mean + torch::exp(p.log_std) *
                          to_tensor(normals(rng, static_cast<size_t>(n) * m.ad), n, m.ad);
    auto a = torch::tanh(u);
    auto logp_u = normal_log_prob(u, p.mean, p.log_std);
    logp = logp_u - tanh_log_det(u);
    auto qa = m.min_q(obs, feat_d, a);
    torch::Tensor actor_loss, kl;
    if (m.ris) {
      // Prior policy: the target actor's density at the same action, averaged over the K
      // imagined subgoals. tanh's Jacobian is common to pi and every prior term, so the KL is
      // taken on the pre-tanh action u as RIS's code does (it differs only inside epsilon).
      // log(mean_k p_k + eps) is evaluated as logaddexp(logsumexp_k - log K, log eps): the same
      // number, without float overflow or underflow for peaked densities.
      Gaussian pt = m.policy(m.actor_t, obs.repeat_interleave(K, 0), sub_feat);
      auto lpk = normal_log_prob(u.repeat_interleave(K, 0), pt.mean, pt.log_std).view({n, K});
      auto prior = torch::logsumexp(lpk, 1, true) - std::log(static_cast<double>(K));
      if (r.epsilon > 0)
        prior = torch::logaddexp(prior, torch::full_like(prior, std::log(r.epsilon)));
      kl = logp_u - prior;
      actor_loss = (r.alpha * kl - qa).mean();
    } else {
      actor_loss = (alpha * logp - qa).mean();
    }
    m.actor_opt->zero_grad();
    actor_loss.backward();
    if (!all_finite(actor_loss) || !m.actor_opt->grads_finite()) {
      m.actor_opt->zero_grad();
      st.nonfinite = all_finite(actor_loss) ? "actor gradient" : "actor loss";
      return st;
    }
    m.actor_opt->step();
    m.last_actor_loss = actor_loss.item<double>();
    rs.log_prob = logp.mean().item<double>();
    if (m.ris) rs.kl = kl.mean().item<double>();
  }

  // sac: temperature towards the target entropy -act_dim
  if (!m.ris) {
    auto alpha_loss =
        -(m.log_alpha * (logp.detach() - static_cast<double>(m.ad))).mean();  // H* = -act_dim
    m.alpha_opt->zero_grad();
    alpha_loss.backward();
    if (!all_finite(alpha_loss) || !m.alpha_opt->grads_finite()) {
      m.alpha_opt->zero_grad();
      st.nonfinite = "entropy temperature loss";
      return st;
    }
    m.alpha_opt->step();
  }

  soft_update(*m.q1_t, *m.q1, t.tau);
  soft_update(*m.q2_t, *m.q2, t.tau);
  if (m.ris) soft_update(*m.actor_t, *m.actor, t.tau);

  // ris: pi_H by advantage-weighted regression onto the candidates. The cost of reaching g_i
  // through a point c is max(|V(s_i, c)|, |V(c, g_i)|); the baseline is that cost at pi_H's mean.
  if (m.ris) {
    auto hd = m.high_dist(obs_full, gn);
    torch::Tensor w;
    {
      torch::NoGradGuard no_grad;
      // The state at the mean mu_i is approximated by s_i with its achieved-goal entries set to
      // mu_i (the rest, velocities and joints, stays s_i's); they are where the env declares them
      // (EnvSpec::achieved_in_obs), obs[0:goal_dim] when it declares none.
      auto mu = hd.first.detach();
      auto obs_mu_raw = obs_raw.clone();
      const int at = std::max(0, m.spec.achieved_in_obs);
      obs_mu_raw.slice(1, at, at + m.gd).copy_(mu * m.goal_half + m.goal_center);
      // the four values V(s, c), V(c, g), V(s, mu), V(s at mu, g) in one pass, 4n rows
      auto o4_raw = torch::cat({obs_raw, cand_obs_raw, obs_raw, obs_mu_raw}, 0);
      auto g4 = torch::cat({cand_gn, gn, mu, gn}, 0);
      auto v = m.value(m.view_obs(o4_raw), m.goal_features(g4, o4_raw))
                   .clamp(-r.value_clip, 0.0)
                   .abs()
                   .view({4, n, 1});
      auto cost_c = torch::max(v[0], v[1]);
      auto cost_mu = torch::max(v[2], v[3]);
      auto adv = cost_mu - cost_c;
      w = torch::softmax(adv / r.lambda, 0);
      rs.adv_mean = adv.mean().item<double>();
    }
    auto high_loss = -(w * laplace_log_prob(cand_gn, hd.first, hd.second)).mean();
    m.high_opt->zero_grad();
    high_loss.backward();
    if (!all_finite(high_loss) || !m.high_opt->grads_finite()) {
      m.high_opt->zero_grad();
      st.nonfinite = all_finite(high_loss) ? "high-level gradient" : "high-level loss";
      return st;
    }
    m.high_opt->step();
    rs.high_loss = high_loss.item<double>();
  }

  if (train_vq && m.s.vq.restart_interval > 0 && m.updates % m.s.vq.restart_interval == 0)
    st.restarted_codes = m.ae->restart_dead(ap, rng);

  st.critic_loss = critic_loss.item<double>();
  st.actor_loss = m.last_actor_loss;
  st.q_mean = c1.mean().item<double>();
  if (train_vq) {
    st.vq_commit = ap.q.loss.item<double>();
    st.vq_recon = ap.recon.item<double>();
  }
  m.last = rs;
  return st;
}

VQStats RISAgent::vq_stats() const { return impl_->ae->stats(); }

// policy_only: what acting and the planner's distances need (see LowLevelAgent::save_policy)
std::string RISAgent::archive(bool policy_only) const {
  const Impl& m = *impl_;
  torch::serialize::OutputArchive ar;
  // which of the two algorithms wrote the archive, checked first on load
  ar.write("ris_algo", torch::tensor(static_cast<int64_t>(m.ris ? 1 : 0)));
  if (policy_only) ar.write("policy_only", torch::tensor(int64_t{1}));
  save_relative_tag(ar, m.s.relative_goal);
  m.ae->save(ar);
  // SAC has no target actor; RIS's prior policy comes from one
  save_actor_critic(ar, m, policy_only, /*with_actor_target=*/m.ris);
  if (!policy_only) save_opt(ar, "ae_opt", *m.ae->opt);
  if (m.ris) {
    save_module(ar, "high", *m.high);
    if (!policy_only) save_opt(ar, "high_opt", *m.high_opt);
  } else {
    ar.write("log_alpha", m.log_alpha.detach());
    if (!policy_only) save_opt(ar, "alpha_opt", *m.alpha_opt);
  }
  ar.write("updates", torch::tensor(static_cast<int64_t>(m.updates)));
  ar.write("last_actor_loss", torch::tensor(m.last_actor_loss, torch::kFloat64));
  return archive_bytes(ar);
}

std::string RISAgent::save() const { return archive(false); }
std::string RISAgent::save_policy() const { return archive(true); }

void RISAgent::load(const std::string& bytes, const std::string& source) {
  Impl& m = *impl_;
  read_archive(bytes, source, "learner state", [&](torch::serialize::InputArchive& ar) {
    torch::Tensor tag;
    ar.read("ris_algo", tag);
    const bool was_ris = tag.item<int64_t>() == 1;
    if (was_ris != m.ris)
      throw Error(source + ": learner state is for low.algo=" + (was_ris ? "ris" : "sac") +
                  ", not " + m.s.algo);
    torch::Tensor po;
    const bool policy_only = ar.try_read("policy_only", po);
    check_relative_tag(ar, m.s.relative_goal, source);
    m.ae->load(ar);
    load_actor_critic(ar, m, policy_only, /*with_actor_target=*/m.ris);
    if (!policy_only) load_opt(ar, "ae_opt", *m.ae->opt);
    if (m.ris) {
      load_module(ar, "high", *m.high);
      if (!policy_only) load_opt(ar, "high_opt", *m.high_opt);
    } else {
      torch::Tensor la;
      ar.read("log_alpha", la);
      torch::NoGradGuard no_grad;
      m.log_alpha.copy_(la.view_as(m.log_alpha));
      if (!policy_only) load_opt(ar, "alpha_opt", *m.alpha_opt);
    }
    torch::Tensor u, l;
    ar.read("updates", u);
    ar.read("last_actor_loss", l);
    m.updates = u.item<int64_t>();
    m.last_actor_loss = l.item<double>();
  });
}

}  // namespace dgrl
