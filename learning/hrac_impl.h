#pragma once
// HRACManager's state, shared by learning/hrac.cpp (acting, updates, the adjacency network) and
// learning/hrac_archive.cpp (checkpoints and policy export). Private to learning/: torch header.
#include <torch/torch.h>

#include <map>
#include <memory>
#include <vector>

#include "learning/actor_critic.h"
#include "learning/adam.h"
#include "learning/hrac.h"
#include "learning/nets.h"

namespace dgrl {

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

}  // namespace dgrl
