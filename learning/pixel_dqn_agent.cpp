#include "learning/pixel_dqn_agent.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.h"
#include "learning/actor_critic.h"
#include "learning/adam.h"
#include "learning/discrete_action.h"
#include "learning/goal_autoencoder.h"
#include "learning/infomax.h"
#include "learning/nets.h"
#include "learning/vq.h"

namespace dgrl {

struct PixelDQNAgent::Impl {
  Impl(const EnvSpec& sp, const LowLevelSettings& st, GoalQuantizer& quantizer)
      : spec(sp), s(st), na(sp.num_actions), od(sp.obs_dim), gd(sp.goal_dim) {
    // the networks come from the run's stream, right after the quantizer's draws, as every
    // learner's do
    torch_quantizer(quantizer, "low-level learner pixel_dqn").continue_stream();
    phi = InfoMax(sp.frame_px, s.dim);
    phi_opt = std::make_unique<FusedAdam>(phi->parameters(), adam_settings(s.dim.lr));
    const int gfeat = s.bottleneck ? s.vq.groups * s.vq.group_dim : s.dim.feature_dim;
    std::vector<torch::Tensor> q_params;
    if (s.bottleneck) {
      proj = torch::nn::Linear(s.dim.feature_dim, gfeat);
      vq = FactorizedVQ(s.vq);
      q_params = proj->parameters();
    }
    q = make_mlp(s.dim.feature_dim + gfeat, s.actor_critic.hidden, na);
    q_t = make_mlp(s.dim.feature_dim + gfeat, s.actor_critic.hidden, na);
    hard_update(*q_t, *q);
    for (auto& p : q->parameters()) q_params.push_back(p);
    q_opt = std::make_unique<FusedAdam>(
        q_params, adam_settings(s.actor_critic.critic_lr, s.actor_critic.critic_weight_decay));
  }

  // the frames of n goals (n x goal_dim world units) as raw pixel rows
  torch::Tensor goal_frames(const float* goals, int n) const {
    std::vector<double> g(gd), row(od);
    auto out = torch::empty({n, od});
    float* p = out.data_ptr<float>();
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < gd; ++k) g[k] = goals[static_cast<size_t>(i) * gd + k];
      spec.goal_observation(g.data(), row.data());
      for (int k = 0; k < od; ++k) p[static_cast<size_t>(i) * od + k] = static_cast<float>(row[k]);
    }
    return out;
  }

  // The goal input of phi(goal frames): the features themselves, or with the bottleneck z_q of
  // W phi (straight-through) with its commitment loss, indices and pre-quantization z.
  struct GoalIn {
    torch::Tensor feat, commit, indices, z;
  };
  GoalIn goal_input(const torch::Tensor& phi_g, Rng* init_rng) {
    if (!s.bottleneck) return {phi_g, {}, {}, {}};
    GoalIn g;
    g.z = proj(phi_g);
    // the first value update fills the codebooks from its batch; acting before it (evaluations
    // while phi pretrains) reads the codebooks as they were built
    if (!vq->initialized() && init_rng != nullptr) vq->init_from(g.z.detach(), *init_rng);
    const VQOutput o = vq->forward(g.z, false);
    g.feat = o.z_q;
    g.commit = o.loss;
    g.indices = o.indices;
    return g;
  }

  torch::Tensor qv(torch::nn::Sequential& net, const torch::Tensor& phi_o, const torch::Tensor& g) {
    return net->forward(torch::cat({phi_o, g}, 1));
  }

  // Q of n raw observations and goals (world units), no gradient
  torch::Tensor q_of(const float* obs, const float* goals, int n) {
    torch::NoGradGuard no_grad;
    auto o = torch::from_blob(const_cast<float*>(obs), {n, od});
    auto phis = phi->features(torch::cat({o, goal_frames(goals, n)}, 0));
    auto g = goal_input(phis.narrow(0, n, n), nullptr);
    return qv(q, phis.narrow(0, 0, n), g.feat);
  }

  EnvSpec spec;
  LowLevelSettings s;
  int na, od, gd;
  InfoMax phi{nullptr};
  torch::nn::Linear proj{nullptr};
  FactorizedVQ vq{nullptr};
  torch::nn::Sequential q{nullptr}, q_t{nullptr};
  std::unique_ptr<FusedAdam> phi_opt, q_opt;
  long long updates = 0;
  // the last goal's input to Q, valid while no update has changed phi, W or the codebooks
  Vec cached_goal;
  torch::Tensor cached_feat;
  long long cached_updates = -1;
};

PixelDQNAgent::PixelDQNAgent(const EnvSpec& spec, const LowLevelSettings& settings,
                             GoalQuantizer& quantizer) {
  const std::string who = "low.algo pixel_dqn: env " + spec.name;
  if (spec.num_actions <= 0 || spec.act_dim != 1)
    throw Error(who + " has continuous actions; pixel_dqn acts in discrete envs only");
  if (spec.frame_px <= 0 || spec.obs_dim != 3 * spec.frame_px * spec.frame_px)
    throw Error(who + " has no frame observations (use low.algo dqn for vector observations)");
  if (!spec.goal_observation)
    throw Error(who + " cannot show its goals as observations (use low.algo dqn)");
  if (settings.relative_goal)
    throw Error("low.relative_goal: pixel_dqn sees goals as frames; set low.relative_goal: false");
  impl_ = std::make_unique<Impl>(spec, settings, quantizer);
}
PixelDQNAgent::~PixelDQNAgent() = default;

const LowLevelSettings& PixelDQNAgent::settings() const { return impl_->s; }
long long PixelDQNAgent::updates() const { return impl_->updates; }

std::vector<double> PixelDQNAgent::q_values(const double* obs, const Subgoal& subgoal) const {
  Impl& m = *impl_;
  torch::NoGradGuard no_grad;
  auto o = to_tensor(obs, 1, m.od);
  auto phi_o = m.phi->features(o);
  torch::Tensor g;
  if (subgoal.is_code) {
    if (!m.s.bottleneck)
      throw Error("PixelDQNAgent::act: a code subgoal needs the bottleneck (low.bottleneck true)");
    if (static_cast<int>(subgoal.code.size()) != m.s.vq.groups)
      throw Error("PixelDQNAgent::act: a code of " + std::to_string(subgoal.code.size()) +
                  " groups for codebooks of " + std::to_string(m.s.vq.groups));
    std::vector<int64_t> idx(subgoal.code.begin(), subgoal.code.end());
    for (int64_t i : idx)
      if (i < 0 || i >= m.s.vq.codes)
        throw Error("PixelDQNAgent::act: code " + to_string(subgoal.code) + " is outside [0, " +
                    std::to_string(m.s.vq.codes) + ")");
    g = m.vq->embed(torch::tensor(idx, torch::kLong).view({1, m.s.vq.groups}));
  } else if (m.cached_updates == m.updates && m.cached_goal == subgoal.goal) {
    g = m.cached_feat;  // an episode asks about one goal every step
  } else {
    std::vector<float> goal(subgoal.goal.begin(), subgoal.goal.end());
    g = m.goal_input(m.phi->features(m.goal_frames(goal.data(), 1)), nullptr).feat;
    m.cached_goal = subgoal.goal;
    m.cached_feat = g;
    m.cached_updates = m.updates;
  }
  auto q = m.qv(m.q, phi_o, g).contiguous();
  const float* p = q.data_ptr<float>();
  return {p, p + m.na};
}

void PixelDQNAgent::act(const double* obs, const Subgoal& subgoal, double* action) const {
  action[0] = greedy_index(q_values(obs, subgoal));
}

bool PixelDQNAgent::act_sample(const double* obs, const Subgoal& subgoal, Rng& rng,
                               double* action) const {
  epsilon_greedy(
      impl_->s.dqn.epsilon, impl_->na, rng, [&] { return q_values(obs, subgoal); }, action);
  return true;
}

void PixelDQNAgent::act_batch(const float* obs, const float* goals, int n, float* actions) const {
  auto q = impl_->q_of(obs, goals, n).argmax(1).contiguous();
  const int64_t* p = q.data_ptr<int64_t>();
  for (int i = 0; i < n; ++i) actions[i] = static_cast<float>(p[i]);
}

void PixelDQNAgent::distance_batch(const float* obs, const float* goals, int n, float* out) const {
  auto v = std::get<0>(impl_->q_of(obs, goals, n).max(1)).contiguous();
  const float* p = v.data_ptr<float>();
  for (int i = 0; i < n; ++i)
    out[i] = static_cast<float>(
        value_to_steps(p[i], impl_->s.actor_critic.gamma, impl_->spec.sparse_reward));
}

double PixelDQNAgent::dim_loss(const float* frames, int n) const {
  torch::NoGradGuard no_grad;
  auto rows = torch::from_blob(const_cast<float*>(frames), {n, impl_->od});
  return impl_->phi->loss(rows).item<double>();
}

CodeTuple PixelDQNAgent::goal_code(const double* goal) const {
  Impl& m = *impl_;
  if (!m.s.bottleneck) throw Error("PixelDQNAgent::goal_code: the agent has no bottleneck");
  torch::NoGradGuard no_grad;
  std::vector<float> g(goal, goal + m.gd);
  auto in = m.goal_input(m.phi->features(m.goal_frames(g.data(), 1)), nullptr);
  auto idx = in.indices.contiguous();
  const int64_t* p = idx.data_ptr<int64_t>();
  return CodeTuple(p, p + m.s.vq.groups);
}

UpdateStats PixelDQNAgent::update(const Batch& batch, Rng& rng) {
  Impl& m = *impl_;
  const ActorCriticSettings& t = m.s.actor_critic;
  const DIMSettings& d = m.s.dim;
  UpdateStats st;
  const int n = batch.n;
  auto obs = to_tensor(batch.obs, n, m.od);
  auto next = to_tensor(batch.next_obs, n, m.od);
  auto rew = to_tensor(batch.reward, n, 1);
  if (!all_finite(obs) || !all_finite(next) || !all_finite(rew)) {
    st.nonfinite = "batch input";
    return st;
  }
  const bool pretraining = m.updates < d.pretrain_updates;
  const bool dim_step = pretraining || (d.train_interval > 0 &&
                                        (m.updates - d.pretrain_updates) % d.train_interval == 0);
  if (dim_step) {
    // phi learns from the batch's frames alone: nothing of the task reaches it
    auto loss = m.phi->loss(obs);
    if (!guarded_step(*m.phi_opt, loss, "DIM", &st.nonfinite)) return st;
    st.vq_recon = loss.item<double>();
  }
  if (pretraining) {
    ++m.updates;
    return st;
  }
  const auto idx = action_indices(to_tensor(batch.action, n, 1), m.na, "PixelDQNAgent::update");
  torch::Tensor phi_o, phi_n, phi_g;
  {
    torch::NoGradGuard no_grad;  // the value loss never trains phi
    auto phis = m.phi->features(torch::cat({obs, next, m.goal_frames(batch.goal.data(), n)}, 0));
    phi_o = phis.narrow(0, 0, n);
    phi_n = phis.narrow(0, n, n);
    phi_g = phis.narrow(0, 2 * n, n);
  }
  Impl::GoalIn g = m.goal_input(phi_g, &rng);
  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    auto gf = g.feat.detach();
    auto q_next_t = m.qv(m.q_t, phi_n, gf);
    torch::Tensor next_v;
    if (m.s.dqn.double_q) {
      next_v = q_next_t.gather(1, m.qv(m.q, phi_n, gf).argmax(1, /*keepdim=*/true));
    } else {
      next_v = std::get<0>(q_next_t.max(1, /*keepdim=*/true));
    }
    y = td_target(rew, next_v, t, m.spec.sparse_reward);
  }
  auto q_taken = m.qv(m.q, phi_o, g.feat).gather(1, idx);
  auto critic = t.critic_loss == CriticLoss::kHuber ? torch::smooth_l1_loss(q_taken, y)
                                                    : torch::mse_loss(q_taken, y);
  auto loss = m.s.bottleneck ? critic + g.commit : critic;
  if (!guarded_step(*m.q_opt, loss, "critic", &st.nonfinite)) return st;
  if (m.s.bottleneck) {
    m.vq->ema_update(g.z.detach(), g.indices);
    const long long done = m.updates + 1 - d.pretrain_updates;
    if (m.s.vq.restart_interval > 0 && done % m.s.vq.restart_interval == 0)
      st.restarted_codes = m.vq->restart_dead(g.z.detach(), rng);
    st.vq_commit = g.commit.item<double>();
  }
  soft_update(*m.q_t, *m.q, t.tau);
  ++m.updates;
  st.critic_loss = critic.item<double>();
  st.q_mean = q_taken.mean().item<double>();
  return st;
}

std::string PixelDQNAgent::archive(bool policy_only) const {
  const Impl& m = *impl_;
  torch::serialize::OutputArchive ar;
  ar.write("pixel_dqn_actions", torch::tensor(static_cast<int64_t>(m.na)));
  ar.write("pixel_dqn_bottleneck", torch::tensor(static_cast<int64_t>(m.s.bottleneck)));
  if (policy_only) ar.write("policy_only", torch::tensor(int64_t{1}));
  save_module(ar, "phi", *m.phi);
  if (m.s.bottleneck) {
    save_module(ar, "proj", *m.proj);
    save_module(ar, "vq", *m.vq);
  }
  save_module(ar, "q", *m.q);
  if (!policy_only) {
    save_module(ar, "q_t", *m.q_t);
    save_opt(ar, "phi_opt", *m.phi_opt);
    save_opt(ar, "q_opt", *m.q_opt);
  }
  ar.write("updates", torch::tensor(static_cast<int64_t>(m.updates)));
  return archive_bytes(ar);
}

std::string PixelDQNAgent::save() const { return archive(false); }
std::string PixelDQNAgent::save_policy() const { return archive(true); }

void PixelDQNAgent::load(const std::string& bytes, const std::string& source) {
  Impl& m = *impl_;
  read_archive(bytes, source, "learner state", [&](torch::serialize::InputArchive& ar) {
    check_actions_tag(ar, "pixel_dqn_actions", "a pixel goal-DQN learner's (low.algo pixel_dqn)",
                      m.na, source);
    torch::Tensor tag;
    ar.read("pixel_dqn_bottleneck", tag);
    if ((tag.item<int64_t>() != 0) != m.s.bottleneck)
      throw Error(source + ": learner state was saved with low.bottleneck " +
                  (tag.item<int64_t>() != 0 ? "true" : "false") + " (use the run's config)");
    const bool policy_only = ar.try_read("policy_only", tag);
    load_module(ar, "phi", *m.phi);
    if (m.s.bottleneck) {
      load_module(ar, "proj", *m.proj);
      load_module(ar, "vq", *m.vq);
    }
    load_module(ar, "q", *m.q);
    if (policy_only) {
      hard_update(*m.q_t, *m.q);
    } else {
      load_module(ar, "q_t", *m.q_t);
      load_opt(ar, "phi_opt", *m.phi_opt);
      load_opt(ar, "q_opt", *m.q_opt);
    }
    torch::Tensor u;
    ar.read("updates", u);
    m.updates = u.item<int64_t>();
    m.cached_updates = -1;  // the loaded networks answer anew
  });
}

}  // namespace dgrl
