// HRACManager's archives: the whole state for checkpoints, the networks alone for `dgrl export`.
#include <sstream>
#include <string>

#include "core/error.h"
#include "learning/hrac.h"
#include "learning/hrac_impl.h"

namespace dgrl {

namespace {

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
