#include "learning/a2c_agent.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "learning/actor_critic.h"
#include "learning/discrete_action.h"

namespace dgrl {

std::vector<double> segment_returns(const std::vector<double>& rewards, double gamma, int horizon) {
  const int n = static_cast<int>(rewards.size());
  const int h = std::max(1, horizon);
  std::vector<double> out(rewards.size());
  for (int t = n - 1; t >= 0; --t) {
    const bool segment_end = t == n - 1 || (t + 1) % h == 0;
    out[t] = rewards[t] + (segment_end ? 0.0 : gamma * out[t + 1]);
  }
  return out;
}

// The shared parts (goal features over the quantizer, counters, the guarded step with the
// quantizer's, the statistics) are ActorCriticAgent::Parts'. Of its ActorCritic, actor is the
// policy head, q1 the value head, and critic_opt the one Adam over both.
struct A2CAgent::Impl : ActorCriticAgent::Parts {
  Impl(const EnvSpec& sp, const LowLevelSettings& st, GoalQuantizer& q)
      : Parts(sp, st, q), na(sp.num_actions) {
    const int in = od + goals->feature_dim();
    // model.py LowLevelPolicyNet builds action_fc, then value_fc
    ac.actor = make_mlp(in, s.actor_critic.hidden, na);
    ac.q1 = make_mlp(in, s.actor_critic.hidden, 1);
    std::vector<torch::Tensor> params = ac.actor->parameters();
    for (auto& p : ac.q1->parameters()) params.push_back(p);
    ac.critic_opt = std::make_unique<FusedAdam>(
        params, adam_settings(s.actor_critic.actor_lr, s.actor_critic.critic_weight_decay));
  }

  torch::Tensor logits(const torch::Tensor& o, const torch::Tensor& f) {
    return ac.actor->forward(torch::cat({o, f}, 1));
  }

  // the policy head's logits for one observation and subgoal (plain loops, as TD3Agent::act)
  std::vector<float> row_logits(const double* obs, const Subgoal& subgoal) {
    torch::NoGradGuard no_grad;
    std::vector<float> in(static_cast<size_t>(od + goals->feature_dim()));
    goals->row_input(obs, subgoal, "A2CAgent::act", in.data());
    std::vector<float> l;
    mlp_row(ac.actor, in.data(), &l);
    return l;
  }

  int na;  // action count
};

A2CAgent::A2CAgent(const EnvSpec& spec, const LowLevelSettings& settings,
                   GoalQuantizer& quantizer) {
  if (spec.num_actions <= 0 || spec.act_dim != 1)
    throw Error("env: " + spec.name +
                " has continuous actions; low.algo a2c acts in discrete envs only (use td3, sac "
                "or ris)");
  if (!spec.sparse_reward)
    throw Error(
        "low.algo: a2c rewards reaching the subgoal (1, else 0) from the env's sparse "
        "reward, and " +
        spec.name + "'s reward is dense; use low.algo: dqn");
  impl_ = std::make_unique<Impl>(spec, settings, quantizer);
}
A2CAgent::~A2CAgent() = default;

const LowLevelSettings& A2CAgent::settings() const { return impl_->s; }
long long A2CAgent::updates() const { return impl_->updates; }

std::vector<double> A2CAgent::probabilities(const double* obs, const Subgoal& subgoal) const {
  const std::vector<float> l = impl_->row_logits(obs, subgoal);
  const float top = *std::max_element(l.begin(), l.end());
  std::vector<double> p(l.size());
  double sum = 0;
  for (size_t a = 0; a < l.size(); ++a) sum += p[a] = std::exp(static_cast<double>(l[a] - top));
  for (double& v : p) v /= sum;
  return p;
}

void A2CAgent::act(const double* obs, const Subgoal& subgoal, double* action) const {
  const std::vector<float> l = impl_->row_logits(obs, subgoal);
  action[0] = greedy_index(std::vector<double>(l.begin(), l.end()));
}

bool A2CAgent::act_sample(const double* obs, const Subgoal& subgoal, Rng& rng,
                          double* action) const {
  // one draw per step, inverted through the cumulative probabilities
  const std::vector<double> p = probabilities(obs, subgoal);
  const double u = rng.uniform();
  double cum = 0;
  int a = static_cast<int>(p.size()) - 1;
  for (int k = 0; k < static_cast<int>(p.size()); ++k) {
    cum += p[k];
    if (u < cum) {
      a = k;
      break;
    }
  }
  action[0] = a;
  return true;
}

void A2CAgent::act_batch(const float* obs, const float* goals, int n, float* actions) const {
  torch::NoGradGuard no_grad;
  Impl& m = *impl_;
  auto o_raw = torch::from_blob(const_cast<float*>(obs), {n, m.od}).clone();
  auto f = m.goals->raw_features(goals, n, o_raw);
  auto best = m.logits(m.goals->view_obs(o_raw), f).argmax(1).contiguous();
  const int64_t* p = best.data_ptr<int64_t>();
  for (int i = 0; i < n; ++i) actions[i] = static_cast<float>(p[i]);
}

void A2CAgent::distance_batch(const float*, const float*, int, float*) const {
  throw Error(
      "graph.edge_cost: critic asks the low level for distances, which low.algo a2c's value "
      "(discounted arrivals inside a segment) does not give; use graph.edge_cost: mean_steps");
}

UpdateStats A2CAgent::update(const Batch& batch, Rng& rng) {
  Impl& m = *impl_;
  GoalFeatures& gf = *m.goals;
  const ActorCriticSettings& t = m.s.actor_critic;
  const int n = batch.n;
  UpdateStats st;
  ActorCriticAgent::Parts::BatchTensors b;
  if (!m.tensors_of(batch, &b, &st)) return st;
  const auto idx = action_indices(b.act, m.na, "A2CAgent::update");
  GoalFeatures::Pass pass;  // the quantizer's autoencoder pass on the episode's goals
  if (!gf.begin_pass(b.gn, rng, &pass, &st.nonfinite)) return st;
  const GoalFeatures::BatchFeatures feat = gf.batch_features(b.gn, pass, b.obs_raw, b.next_obs_raw);

  std::vector<double> r(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) r[i] = batch.reward[i] + 1.0;  // 0/-1 -> HRAC's 1/0
  const std::vector<double> ret = segment_returns(r, t.gamma, m.s.a2c.horizon);
  auto R = to_tensor(ret.data(), n, 1);

  auto logp = torch::log_softmax(m.logits(b.obs, feat.at_d), 1);
  auto logp_a = logp.gather(1, idx);
  auto v = m.ac.q1->forward(torch::cat({b.obs, feat.at}, 1));
  auto adv = R - v;
  auto policy_loss = -(adv.detach() * logp_a).mean();
  auto value_loss = adv.pow(2).mean();
  auto entropy = -(logp.exp() * logp).sum(1).mean();
  auto loss = policy_loss + value_loss - m.s.a2c.entropy * entropy;
  if (!all_finite(policy_loss)) {
    st.nonfinite = "policy loss";
    return st;
  }
  if (!m.step_critic(loss, pass, &st)) return st;
  m.last_actor_loss = policy_loss.item<double>();
  m.finish(value_loss, v, pass, rng, &st);
  return st;
}

std::string A2CAgent::archive(bool policy_only) const {
  const Impl& m = *impl_;
  torch::serialize::OutputArchive ar;
  save_discrete_head(ar, "a2c_actions", m.na, policy_only, m.s.relative_goal);
  m.goals->ae.save(ar);
  save_module(ar, "pi", *m.ac.actor);
  save_module(ar, "v", *m.ac.q1);
  if (!policy_only) {
    save_opt(ar, "opt", *m.ac.critic_opt);
    save_opt(ar, "ae_opt", *m.goals->ae.opt);
  }
  ar.write("updates", torch::tensor(static_cast<int64_t>(m.updates)));
  ar.write("last_actor_loss", torch::tensor(m.last_actor_loss, torch::kFloat64));
  return archive_bytes(ar);
}

std::string A2CAgent::save() const { return archive(false); }
std::string A2CAgent::save_policy() const { return archive(true); }

void A2CAgent::load(const std::string& bytes, const std::string& source) {
  Impl& m = *impl_;
  read_archive(bytes, source, "learner state", [&](torch::serialize::InputArchive& ar) {
    const bool policy_only = load_discrete_head(
        ar, "a2c_actions", "an A2C learner's (low.algo a2c)", m.na, m.s.relative_goal, source);
    m.goals->ae.load(ar);
    load_module(ar, "pi", *m.ac.actor);
    load_module(ar, "v", *m.ac.q1);
    if (!policy_only) {
      load_opt(ar, "opt", *m.ac.critic_opt);
      load_opt(ar, "ae_opt", *m.goals->ae.opt);
    }
    torch::Tensor u, l;
    ar.read("updates", u);
    ar.read("last_actor_loss", l);
    m.updates = u.item<int64_t>();
    m.last_actor_loss = l.item<double>();
  });
}

}  // namespace dgrl
