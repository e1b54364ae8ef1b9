#include "learning/actor_critic.h"

#include "core/error.h"
#include "learning/threads.h"

namespace dgrl {

void ActorCritic::make_critics(int in, const std::vector<int>& hidden) {
  q1 = make_mlp(in, hidden, 1);
  q2 = make_mlp(in, hidden, 1);
  q1_t = make_mlp(in, hidden, 1);
  q2_t = make_mlp(in, hidden, 1);
  hard_update(*q1_t, *q1);
  hard_update(*q2_t, *q2);
}

void ActorCritic::make_optimizers(double actor_lr, double critic_lr, double critic_weight_decay) {
  actor_opt = std::make_unique<FusedAdam>(actor->parameters(), adam_settings(actor_lr));
  std::vector<torch::Tensor> cp = q1->parameters();
  for (auto& p : q2->parameters()) cp.push_back(p);
  critic_opt = std::make_unique<FusedAdam>(cp, adam_settings(critic_lr, critic_weight_decay));
}

torch::Tensor ActorCritic::min_q(const torch::Tensor& in) {
  return torch::min(q1->forward(in), q2->forward(in));
}

torch::Tensor ActorCritic::min_q_target(const torch::Tensor& in) {
  torch::Tensor a, b;
  run_pair([&] { a = q1_t->forward(in); }, [&] { b = q2_t->forward(in); });
  return torch::min(a, b);
}

ActorCritic::Regression ActorCritic::regress(const torch::Tensor& in, const torch::Tensor& y,
                                             bool huber) {
  Regression r;
  auto loss = [&](const torch::Tensor& q) {
    return huber ? torch::smooth_l1_loss(q, y) : torch::mse_loss(q, y);
  };
  torch::Tensor c2;
  run_pair([&] { r.l1 = loss(r.q1 = q1->forward(in)); },
           [&] { r.l2 = loss(c2 = q2->forward(in)); });
  r.loss = r.l1 + r.l2;
  // Without a gradient into the input, the two critics' graphs share no node: each backward
  // can run on its own thread (Parts::step_critic).
  r.split = !in.requires_grad() && !y.requires_grad();
  return r;
}

void ActorCritic::soft_update_critics(double tau) {
  soft_update(*q1_t, *q1, tau);
  soft_update(*q2_t, *q2, tau);
}

void ActorCritic::soft_update_actor(double tau) { soft_update(*actor_t, *actor, tau); }

bool guarded_step(FusedAdam& opt, const torch::Tensor& loss, const std::string& what,
                  std::string* nonfinite) {
  opt.zero_grad();
  loss.backward();
  if (!all_finite(loss) || !opt.grads_finite()) {
    opt.zero_grad();
    *nonfinite = what + (all_finite(loss) ? " gradient" : " loss");
    return false;
  }
  opt.step();
  return true;
}

torch::Tensor td_target(const torch::Tensor& reward, const torch::Tensor& next_value,
                        const ActorCriticSettings& t, bool sparse_reward) {
  auto y = reward + t.gamma * next_value;
  if (t.clip_target && sparse_reward) y = y.clamp(-1.0 / (1.0 - t.gamma), 0.0);
  return y;
}

ActorCriticAgent::Parts::Parts(const EnvSpec& sp, const LowLevelSettings& st,
                               GoalQuantizer& quantizer)
    : spec(sp), s(st), od(sp.obs_dim), gd(sp.goal_dim), ad(sp.act_dim) {
  TorchGoalQuantizer& q = torch_quantizer(quantizer, "low-level learner");
  const VQSettings &have = q.settings(), &want = s.vq;
  if (q.goal_dim() != gd || have.groups != want.groups || have.codes != want.codes ||
      have.group_dim != want.group_dim || have.hidden != want.hidden)
    throw Error(
        "low.vq: the goal quantizer was built for other codes than the learner's settings "
        "(groups, codes, group_dim, hidden or the goal's size differ); build both from one low.vq");
  q.continue_stream();
  goals = std::make_unique<GoalFeatures>(spec, s, q.autoencoder());
}

bool ActorCriticAgent::Parts::tensors_of(const Batch& batch, BatchTensors* b, UpdateStats* st) {
  const int n = batch.n;
  b->obs_raw = to_tensor(batch.obs, n, od);
  b->next_obs_raw = to_tensor(batch.next_obs, n, od);
  b->obs = goals->view_obs(b->obs_raw);
  b->next_obs = goals->view_obs(b->next_obs_raw);
  b->act = to_tensor(batch.action, n, ad);
  b->rew = to_tensor(batch.reward, n, 1);
  b->gn = goals->norm_goal(to_tensor(batch.goal, n, gd));
  if (!all_finite(b->obs) || !all_finite(b->next_obs) || !all_finite(b->act) ||
      !all_finite(b->rew) || !all_finite(b->gn)) {
    st->nonfinite = "batch input (observation, action, reward or goal)";
    return false;
  }
  return true;
}

bool ActorCriticAgent::Parts::step_critic(const torch::Tensor& critic_loss,
                                          const GoalFeatures::Pass& p, UpdateStats* st) {
  return step_critic(critic_loss, nullptr, p, st);
}

bool ActorCriticAgent::Parts::step_critic(const ActorCritic::Regression& r,
                                          const GoalFeatures::Pass& p, UpdateStats* st) {
  return step_critic(r.loss, r.split ? &r : nullptr, p, st);
}

bool ActorCriticAgent::Parts::step_critic(const torch::Tensor& critic_loss,
                                          const ActorCritic::Regression* split,
                                          const GoalFeatures::Pass& p, UpdateStats* st) {
  // A non-finite loss or gradient skips the optimizer steps, so the networks keep their last
  // finite values and the caller decides (stop or roll back) with the state still usable.
  FusedAdam& ae_opt = *goals->ae.opt;
  if (!all_finite(critic_loss)) st->nonfinite = "critic loss";
  if (p.train && st->nonfinite.empty() && !all_finite(p.loss))
    st->nonfinite = "quantizer loss (reconstruction + commitment)";
  if (!st->nonfinite.empty()) return false;
  ac.critic_opt->zero_grad();
  ae_opt.zero_grad();
  if (split) {
    // The sum's backward hands each loss a gradient of exactly 1, so the critics' backward
    // passes on their own threads, then the quantizer's, give the sum's gradients bit for bit.
    run_pair([&] { split->l1.backward(); }, [&] { split->l2.backward(); });
    if (p.train) p.loss.backward();
  } else if (p.train) {
    (critic_loss + p.loss).backward();
  } else {
    critic_loss.backward();
  }
  if (!ac.critic_opt->grads_finite()) st->nonfinite = "critic gradient";
  if (p.train && st->nonfinite.empty() && !ae_opt.grads_finite())
    st->nonfinite = "quantizer gradient";
  if (!st->nonfinite.empty()) {
    ac.critic_opt->zero_grad();
    ae_opt.zero_grad();
    return false;
  }
  if (p.train) goals->step_quantizer(p);
  ac.critic_opt->step();
  ++updates;
  return true;
}

bool ActorCriticAgent::Parts::step_actor(const torch::Tensor& actor_loss, UpdateStats* st) {
  if (!guarded_step(*ac.actor_opt, actor_loss, "actor", &st->nonfinite)) return false;
  last_actor_loss = actor_loss.item<double>();
  return true;
}

void ActorCriticAgent::Parts::finish(const torch::Tensor& critic_loss, const torch::Tensor& q1,
                                     const GoalFeatures::Pass& p, Rng& rng, UpdateStats* st) {
  st->restarted_codes = goals->restart_due(p, updates, rng);
  st->critic_loss = critic_loss.item<double>();
  st->actor_loss = last_actor_loss;
  st->q_mean = q1.mean().item<double>();
  if (p.train) {
    st->vq_commit = p.ae.q.loss.item<double>();
    st->vq_recon = p.ae.recon.item<double>();
  }
}

void ActorCriticAgent::Parts::steps_of(const torch::Tensor& v, int n, float* out) const {
  auto c = v.view({n}).contiguous();
  const float* p = c.data_ptr<float>();
  for (int i = 0; i < n; ++i)
    out[i] = static_cast<float>(value_to_steps(p[i], s.actor_critic.gamma, spec.sparse_reward));
}

void ActorCriticAgent::Parts::save(torch::serialize::OutputArchive& ar, bool policy_only) const {
  save_tag(ar);
  if (policy_only) ar.write("policy_only", torch::tensor(int64_t{1}));
  save_relative_tag(ar, s.relative_goal);
  goals->ae.save(ar);
  save_actor_critic(ar, ac, policy_only, actor_target);
  if (!policy_only) save_opt(ar, "ae_opt", *goals->ae.opt);
  save_own(ar, policy_only);
  ar.write("updates", torch::tensor(static_cast<int64_t>(updates)));
  ar.write("last_actor_loss", torch::tensor(last_actor_loss, torch::kFloat64));
}

void ActorCriticAgent::Parts::load(torch::serialize::InputArchive& ar, const std::string& source) {
  check_tag(ar, source);
  torch::Tensor tag;
  const bool policy_only = ar.try_read("policy_only", tag);
  check_relative_tag(ar, s.relative_goal, source);
  goals->ae.load(ar);
  load_actor_critic(ar, ac, policy_only, actor_target);
  if (!policy_only) load_opt(ar, "ae_opt", *goals->ae.opt);
  load_own(ar, policy_only);
  torch::Tensor u, l;
  ar.read("updates", u);
  ar.read("last_actor_loss", l);
  updates = u.item<int64_t>();
  last_actor_loss = l.item<double>();
}

}  // namespace dgrl
