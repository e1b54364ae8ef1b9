#include "learning/dqn_agent.h"

#include <algorithm>
#include <string>
#include <vector>

#include "core/error.h"
#include "learning/actor_critic.h"
#include "learning/discrete_action.h"

namespace dgrl {

namespace {

int argmax(const float* q, int n) {
  int best = 0;
  for (int a = 1; a < n; ++a)
    if (q[a] > q[best]) best = a;
  return best;
}

}  // namespace

// The shared parts (goal features over the quantizer, counters, the critic's guarded step, the
// update's statistics) are ActorCriticAgent::Parts'; of its ActorCritic only q1 (the Q network),
// q1_t (its target) and critic_opt are in use, and the archive is this learner's own.
struct DQNAgent::Impl : ActorCriticAgent::Parts {
  Impl(const EnvSpec& sp, const LowLevelSettings& st, GoalQuantizer& q)
      : Parts(sp, st, q), na(sp.num_actions) {
    const int in = od + goals->feature_dim();
    ac.q1 = make_mlp(in, s.actor_critic.hidden, na);
    ac.q1_t = make_mlp(in, s.actor_critic.hidden, na);
    hard_update(*ac.q1_t, *ac.q1);
    ac.critic_opt = std::make_unique<FusedAdam>(
        ac.q1->parameters(),
        adam_settings(s.actor_critic.critic_lr, s.actor_critic.critic_weight_decay));
  }

  torch::Tensor q(torch::nn::Sequential& net, const torch::Tensor& o, const torch::Tensor& f) {
    return net->forward(torch::cat({o, f}, 1));
  }

  int na;  // action count
};

DQNAgent::DQNAgent(const EnvSpec& spec, const LowLevelSettings& settings,
                   GoalQuantizer& quantizer) {
  if (spec.num_actions <= 0 || spec.act_dim != 1)
    throw Error("env: " + spec.name +
                " has continuous actions; low.algo dqn acts in discrete envs only (use td3, sac "
                "or ris)");
  impl_ = std::make_unique<Impl>(spec, settings, quantizer);
}
DQNAgent::~DQNAgent() = default;

const LowLevelSettings& DQNAgent::settings() const { return impl_->s; }
long long DQNAgent::updates() const { return impl_->updates; }

std::vector<double> DQNAgent::q_values(const double* obs, const Subgoal& subgoal) const {
  // one row, every env step: plain loops over the weights (mlp_row), as TD3Agent::act
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  std::vector<float> in(static_cast<size_t>(m.od + m.goals->feature_dim()));
  m.goals->row_input(obs, subgoal, "DQNAgent::act", in.data());
  std::vector<float> q;
  mlp_row(m.ac.q1, in.data(), &q);
  return {q.begin(), q.end()};
}

void DQNAgent::act(const double* obs, const Subgoal& subgoal, double* action) const {
  action[0] = greedy_index(q_values(obs, subgoal));
}

bool DQNAgent::act_sample(const double* obs, const Subgoal& subgoal, Rng& rng,
                          double* action) const {
  epsilon_greedy(
      impl_->s.dqn.epsilon, impl_->na, rng, [&] { return q_values(obs, subgoal); }, action);
  return true;
}

void DQNAgent::act_batch(const float* obs, const float* goals, int n, float* actions) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = torch::from_blob(const_cast<float*>(obs), {n, m.od}).clone();
  auto f = m.goals->raw_features(goals, n, o_raw);
  auto q = m.q(m.ac.q1, m.goals->view_obs(o_raw), f).contiguous();
  const float* p = q.data_ptr<float>();
  for (int i = 0; i < n; ++i)
    actions[i] = static_cast<float>(argmax(p + static_cast<size_t>(i) * m.na, m.na));
}

void DQNAgent::distance_batch(const float* obs, const float* goals, int n, float* out) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = torch::from_blob(const_cast<float*>(obs), {n, m.od}).clone();
  auto f = m.goals->raw_features(goals, n, o_raw);
  auto v = std::get<0>(m.q(m.ac.q1, m.goals->view_obs(o_raw), f).max(1));
  m.steps_of(v, n, out);
}

UpdateStats DQNAgent::update(const Batch& batch, Rng& rng) {
  Impl& m = *impl_;
  GoalFeatures& gf = *m.goals;
  const ActorCriticSettings& t = m.s.actor_critic;
  UpdateStats st;
  ActorCriticAgent::Parts::BatchTensors b;
  if (!m.tensors_of(batch, &b, &st)) return st;
  // the stored actions are indices; one outside the net's outputs is another env's replay
  const auto idx = action_indices(b.act, m.na, "DQNAgent::update");
  GoalFeatures::Pass pass;  // the quantizer's autoencoder pass on this batch's goals
  if (!gf.begin_pass(b.gn, rng, &pass, &st.nonfinite)) return st;
  const GoalFeatures::BatchFeatures feat = gf.batch_features(b.gn, pass, b.obs_raw, b.next_obs_raw);

  torch::Tensor y;
  {
    torch::NoGradGuard no_grad;
    auto q_next_t = m.q(m.ac.q1_t, b.next_obs, feat.next_d);
    torch::Tensor next_v;
    if (m.s.dqn.double_q) {
      auto a_star = m.q(m.ac.q1, b.next_obs, feat.next_d).argmax(1, /*keepdim=*/true);
      next_v = q_next_t.gather(1, a_star);
    } else {
      next_v = std::get<0>(q_next_t.max(1, /*keepdim=*/true));
    }
    y = td_target(b.rew, next_v, t, m.spec.sparse_reward);
  }
  auto q_taken = m.q(m.ac.q1, b.obs, feat.at).gather(1, idx);
  auto loss = t.critic_loss == CriticLoss::kHuber ? torch::smooth_l1_loss(q_taken, y)
                                                  : torch::mse_loss(q_taken, y);
  if (!m.step_critic(loss, pass, &st)) return st;
  soft_update(*m.ac.q1_t, *m.ac.q1, t.tau);
  m.finish(loss, q_taken, pass, rng, &st);
  return st;
}

std::string DQNAgent::archive(bool policy_only) const {
  const Impl& m = *impl_;
  torch::serialize::OutputArchive ar;
  save_discrete_head(ar, "dqn_actions", m.na, policy_only, m.s.relative_goal);
  m.goals->ae.save(ar);
  save_module(ar, "q", *m.ac.q1);
  if (!policy_only) {
    save_module(ar, "q_t", *m.ac.q1_t);
    save_opt(ar, "q_opt", *m.ac.critic_opt);
    save_opt(ar, "ae_opt", *m.goals->ae.opt);
  }
  ar.write("updates", torch::tensor(static_cast<int64_t>(m.updates)));
  return archive_bytes(ar);
}

std::string DQNAgent::save() const { return archive(false); }
std::string DQNAgent::save_policy() const { return archive(true); }

void DQNAgent::load(const std::string& bytes, const std::string& source) {
  Impl& m = *impl_;
  read_archive(bytes, source, "learner state", [&](torch::serialize::InputArchive& ar) {
    const bool policy_only = load_discrete_head(ar, "dqn_actions", "a DQN learner's (low.algo dqn)",
                                                m.na, m.s.relative_goal, source);
    m.goals->ae.load(ar);
    load_module(ar, "q", *m.ac.q1);
    if (policy_only) {
      hard_update(*m.ac.q1_t, *m.ac.q1);
    } else {
      load_module(ar, "q_t", *m.ac.q1_t);
      load_opt(ar, "q_opt", *m.ac.critic_opt);
      load_opt(ar, "ae_opt", *m.goals->ae.opt);
    }
    torch::Tensor u;
    ar.read("updates", u);
    m.updates = u.item<int64_t>();
  });
}

}  // namespace dgrl
