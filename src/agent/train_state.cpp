#include "agent/train_state.h"

#include <cmath>
#include <vector>

#include "core/error.h"

namespace dgrl {

nlohmann::json TrainState::to_json() const {
  return {{"step", step},
          {"episodes", episodes},
          {"update_credit", update_credit},
          {"next_eval", next_eval},
          {"next_ckpt", next_ckpt},
          {"next_graph", next_graph},
          {"roll_episodes", roll_episodes},
          {"roll_successes", roll_successes},
          {"roll_steps", roll_steps},
          {"roll_flipped", roll_flipped},
          {"rollbacks", rollbacks},
          {"last_update",
           {last_update.critic_loss, last_update.actor_loss, last_update.q_mean,
            last_update.vq_commit, last_update.vq_recon}},
          {"last_manager",
           {last_manager.critic_loss, last_manager.actor_loss, last_manager.adj_loss,
            last_manager.correction_kept, last_manager.adjacency_loss}},
          {"time", {time.env, time.update, time.plan, time.graph, time.eval, time.total}}};
}

TrainState TrainState::from_json(const nlohmann::json& st, const std::string& path) {
  TrainState s;
  s.step = st.at("step");
  s.episodes = st.at("episodes");
  s.update_credit = st.at("update_credit");
  s.next_eval = st.at("next_eval");
  s.next_ckpt = st.at("next_ckpt");
  s.next_graph = st.at("next_graph");
  s.roll_episodes = st.at("roll_episodes");
  s.roll_successes = st.at("roll_successes");
  s.roll_steps = st.value("roll_steps", 0LL);
  s.roll_flipped = st.value("roll_flipped", 0LL);
  s.rollbacks = st.value("rollbacks", 0);
  const auto& u = st.at("last_update");
  s.last_update.critic_loss = u.at(0);
  s.last_update.actor_loss = u.at(1);
  s.last_update.q_mean = u.at(2);
  s.last_update.vq_commit = u.at(3);
  s.last_update.vq_recon = u.at(4);
  // absent from checkpoints written before the hl/ columns existed
  const auto lm = st.value("last_manager", std::vector<double>(5, 0.0));
  if (lm.size() != 5) throw Error(path + ": checkpoint state field last_manager needs 5 numbers");
  s.last_manager.critic_loss = lm[0];
  s.last_manager.actor_loss = lm[1];
  s.last_manager.adj_loss = lm[2];
  s.last_manager.correction_kept = lm[3];
  s.last_manager.adjacency_loss = lm[4];
  const auto& tm = st.at("time");
  s.time.env = tm.at(0);
  s.time.update = tm.at(1);
  s.time.plan = tm.at(2);
  s.time.graph = tm.at(3);
  s.time.eval = tm.at(4);
  s.time.total = tm.at(5);
  return s;
}

void check_step_finite(const StepResult& r, long long step) {
  auto check = [&](const char* name, const Vec& v) {
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        throw NonFinite{std::string(name) + "[" + std::to_string(i) + "] = " + metric_text(v[i]) +
                            " from the environment",
                        step};
  };
  check("observation", r.obs.observation);
  check("achieved_goal", r.obs.achieved_goal);
  if (!std::isfinite(r.reward))
    throw NonFinite{"reward = " + metric_text(r.reward) + " from the environment", step};
}

const std::vector<std::string> kMetricColumns = {"step",
                                                 "episodes",
                                                 "rollout/success_rate",
                                                 "eval/success_rate",
                                                 "eval/mean_steps",
                                                 "eval/final_distance",
                                                 "eval/mean_return",
                                                 "train/critic_loss",
                                                 "train/actor_loss",
                                                 "train/q_mean",
                                                 "vq/commit",
                                                 "vq/recon",
                                                 "vq/used_codes",
                                                 "vq/perplexity",
                                                 "graph/nodes",
                                                 "graph/edges",
                                                 "graph/components",
                                                 "plan/replans_per_episode",
                                                 "time/elapsed_s",
                                                 "time/steps_per_s",
                                                 "time/env_s",
                                                 "time/update_s",
                                                 "time/plan_s",
                                                 "time/graph_s",
                                                 "time/eval_s"};

const std::vector<std::string> kManagerMetricColumns = {"hl/critic_loss", "hl/actor_loss",
                                                        "hl/adjacency_constraint",
                                                        "hl/correction_kept", "hl/adjacency_loss"};

std::vector<std::string> metric_columns(bool manager, bool can_flip) {
  std::vector<std::string> c = kMetricColumns;
  if (manager) c.insert(c.end(), kManagerMetricColumns.begin(), kManagerMetricColumns.end());
  // the share of training episodes since the last row, and of that row's evaluation episodes,
  // that ended with the body upside down
  if (can_flip) c.insert(c.end(), {"rollout/flipped_rate", "eval/flipped_rate"});
  return c;
}

void record_metrics(Logger& log, TrainState& s, const EvalResult& r, const VQStats& vq,
                    const GoalGraph& graph) {
  int used = 0;
  double perp = 0;
  for (size_t g = 0; g < vq.used_codes.size(); ++g) {
    used += vq.used_codes[g];
    perp += vq.perplexity[g] / vq.used_codes.size();
  }
  auto share = [](long long part, long long whole) {
    return whole ? static_cast<double>(part) / whole : 0;
  };
  const TimeSplit& t = s.time;
  const std::vector<std::pair<const char*, double>> values = {
      {"episodes", static_cast<double>(s.episodes)},
      {"rollout/success_rate", share(s.roll_successes, s.roll_episodes)},
      {"eval/success_rate", r.success_rate},
      {"eval/mean_steps", r.mean_steps},
      {"eval/final_distance", r.mean_final_distance},
      {"eval/mean_return", r.mean_return},
      {"train/critic_loss", s.last_update.critic_loss},
      {"train/actor_loss", s.last_update.actor_loss},
      {"train/q_mean", s.last_update.q_mean},
      {"vq/commit", s.last_update.vq_commit},
      {"vq/recon", s.last_update.vq_recon},
      {"vq/used_codes", static_cast<double>(used)},
      {"vq/perplexity", perp},
      {"graph/nodes", static_cast<double>(graph.num_nodes())},
      {"graph/edges", static_cast<double>(graph.num_edges())},
      {"graph/components", static_cast<double>(graph.connected_components())},
      {"plan/replans_per_episode", r.replans_per_episode},
      {"time/elapsed_s", t.total},
      {"time/steps_per_s", t.total > 0 ? s.step / t.total : 0},
      {"time/env_s", t.env},
      {"time/update_s", t.update},
      {"time/plan_s", t.plan},
      {"time/graph_s", t.graph},
      {"time/eval_s", t.eval},
      {"hl/critic_loss", s.last_manager.critic_loss},
      {"hl/actor_loss", s.last_manager.actor_loss},
      {"hl/adjacency_constraint", s.last_manager.adj_loss},
      {"hl/correction_kept", s.last_manager.correction_kept},
      {"hl/adjacency_loss", s.last_manager.adjacency_loss},
      {"rollout/flipped_rate", share(s.roll_flipped, s.roll_episodes)},
      {"eval/flipped_rate", r.flipped_rate}};
  for (const auto& [key, value] : values) log.record(key, value);
  log.dump(s.step, t.total);
  s.roll_episodes = s.roll_successes = s.roll_steps = s.roll_flipped = 0;
}

}  // namespace dgrl
