#include "learning/td3_agent.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "learning/actor_critic.h"

namespace dgrl {

struct TD3Agent::Impl : ActorCriticAgent::Parts {
  Impl(const EnvSpec& sp, const LowLevelSettings& st, GoalQuantizer& q) : Parts(sp, st, q) {
    const int in = od + goals->feature_dim();
    // torch's generator draws in this order: actor, actor_t, then the critics
    ac.actor = make_mlp(in, s.actor_critic.hidden, ad);
    ac.actor_t = make_mlp(in, s.actor_critic.hidden, ad);
    ac.make_critics(in + ad, s.actor_critic.hidden);
    hard_update(*ac.actor_t, *ac.actor);
    ac.make_optimizers(s.actor_critic.actor_lr, s.actor_critic.critic_lr,
                       s.actor_critic.critic_weight_decay);
  }

  // the deterministic policy tanh(actor(o, f)) at the policy's view of the observation
  torch::Tensor policy(torch::nn::Sequential& net, const torch::Tensor& o, const torch::Tensor& f) {
    return torch::tanh(net->forward(torch::cat({o, f}, 1)));
  }
};

TD3Agent::TD3Agent(const EnvSpec& spec, const LowLevelSettings& settings, GoalQuantizer& quantizer)
    : impl_(std::make_unique<Impl>(spec, settings, quantizer)) {}
TD3Agent::~TD3Agent() = default;

ActorCriticAgent::Parts& TD3Agent::parts() const { return *impl_; }

void TD3Agent::act(const double* obs, const Subgoal& subgoal, double* action) const {
  // One row, every env step: plain loops over the networks' weights (mlp_row, nearest_row), the
  // same steps as act_batch's tensor ops, without their per-op dispatch.
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  std::vector<float> in(static_cast<size_t>(m.od + m.goals->feature_dim()));
  m.goals->row_input(obs, subgoal, "TD3Agent::act", in.data());
  std::vector<float> a;
  mlp_row(m.ac.actor, in.data(), &a);
  for (int k = 0; k < m.ad; ++k) action[k] = std::tanh(a[k]);
}

void TD3Agent::act_batch(const float* obs, const float* goals, int n, float* actions) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  GoalFeatures& gf = *m.goals;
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
    const int64_t r0 = run_of[static_cast<size_t>(lo)];
    const int64_t runs = run_of[static_cast<size_t>(lo + c - 1)] - r0 + 1;
    auto gn = gf.norm_goal(torch::from_blob(&run_goal[static_cast<size_t>(r0) * gd],
                                            {runs, static_cast<int64_t>(gd)}));
    auto part = gf.goal_part(gn, gf.quantized(gn));
    auto rows = torch::from_blob(&run_of[static_cast<size_t>(lo)], {c}, torch::kLong) - r0;
    auto f = gf.seen_from(part.index_select(0, rows), o_raw);
    auto a = m.policy(m.ac.actor, gf.view_obs(o_raw), f).contiguous();
    std::copy(a.data_ptr<float>(), a.data_ptr<float>() + static_cast<size_t>(c) * m.ad,
              actions + static_cast<size_t>(lo) * m.ad);
  }
}

void TD3Agent::distance_batch(const float* obs, const float* goals, int n, float* out) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = torch::from_blob(const_cast<float*>(obs), {n, m.od}).clone();
  auto o = m.goals->view_obs(o_raw);
  auto f = m.goals->raw_features(goals, n, o_raw);
  auto a = m.policy(m.ac.actor, o, f);
  m.steps_of(m.ac.min_q(torch::cat({o, f, a}, 1)), n, out);
}

UpdateStats TD3Agent::update(const Batch& batch, Rng& rng) {
  Impl& m = *impl_;
  GoalFeatures& gf = *m.goals;
  const ActorCriticSettings& t = m.s.actor_critic;
  const int n = batch.n;
  UpdateStats st;
  ActorCriticAgent::Parts::BatchTensors b;
  if (!m.tensors_of(batch, &b, &st)) return st;
  GoalFeatures::Pass pass;  // the quantizer's autoencoder pass on this batch's goals
  if (!gf.begin_pass(b.gn, rng, &pass, &st.nonfinite)) return st;
  const GoalFeatures::BatchFeatures feat = gf.batch_features(b.gn, pass, b.obs_raw, b.next_obs_raw);

  // TD target with clipped target policy smoothing; the noise comes from rng for reproducibility.
  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    std::vector<float> noise(static_cast<size_t>(n) * m.ad);
    for (auto& v : noise) {
      double e = rng.normal() * t.target_noise;
      v = static_cast<float>(std::clamp(e, -t.target_noise_clip, t.target_noise_clip));
    }
    auto na = (m.policy(m.ac.actor_t, b.next_obs, feat.next_d) + to_tensor(noise, n, m.ad))
                  .clamp(-1.0, 1.0);
    auto qt = m.ac.min_q_target(torch::cat({b.next_obs, feat.next_d, na}, 1));
    y = td_target(b.rew, qt, t, m.spec.sparse_reward);
  }
  // HRAC's controller regresses with SmoothL1; plain TD3 with MSE
  const auto critic =
      m.ac.regress(torch::cat({b.obs, feat.at, b.act}, 1), y, t.critic_loss == CriticLoss::kHuber);
  if (!m.step_critic(critic, pass, &st)) return st;

  if (m.updates % t.policy_delay == 0) {
    FrozenParams critic_fixed(*m.ac.q1);  // the actor's loss reaches q1's weights for nothing
    auto a = m.policy(m.ac.actor, b.obs, feat.at_d);
    auto actor_loss = -m.ac.q1->forward(torch::cat({b.obs, feat.at_d, a}, 1)).mean() +
                      t.action_l2 * a.pow(2).mean();
    if (!m.step_actor(actor_loss, &st)) return st;
    m.ac.soft_update_actor(t.tau);
    m.ac.soft_update_critics(t.tau);
  }
  m.finish(critic.loss, critic.q1, pass, rng, &st);
  return st;
}

}  // namespace dgrl
