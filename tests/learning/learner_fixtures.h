#pragma once
// Fixtures of the learner tests (tests/learning): small settings that every learner accepts,
// learners paired with their quantizer as the trainer pairs them, and parameter-by-parameter
// equality of two networks.
#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "learning/goal_quantizer.h"
#include "learning/low_level.h"
#include "learning/ris_agent.h"
#include "learning/td3_agent.h"

namespace dgrl {

// A learner of `algo` (td3, sac, ris) small enough for the toy task (toy_spec2d, toy_batch):
// 32-wide networks, 8 codes per group, dead-code restarts every 3 updates, RIS's pi_H with 4
// imagined subgoals per state (TD3 ignores the RIS fields).
inline LowLevelSettings tiny_learner(const std::string& algo, bool bottleneck) {
  LowLevelSettings s;
  s.algo = parse_enum(low_level_algos(), "low.algo", algo);
  s.bottleneck = bottleneck;
  s.actor_critic.hidden = {32, 32};
  s.actor_critic.batch_size = 16;
  s.vq.hidden = {16};
  s.vq.codes = 8;
  s.vq.restart_interval = 3;
  s.ris.high_hidden = {32, 32};
  s.ris.n_ensemble = 4;
  return s;
}

// A learner over a quantizer of its own, built as the trainer builds the two (the quantizer
// first, from the seed): a TD3Agent or RISAgent that also answers the quantizer's questions.
struct OwnQuantizer {
  OwnQuantizer(const EnvSpec& spec, const LowLevelSettings& s, uint64_t seed)
      : quantizer(make_goal_quantizer(spec, s.vq, seed)) {}
  std::unique_ptr<GoalQuantizer> quantizer;
};
template <class L>
struct WithQuantizer : OwnQuantizer, L {
  WithQuantizer(const EnvSpec& spec, const LowLevelSettings& s, uint64_t seed)
      : OwnQuantizer(spec, s, seed), L(spec, s, *quantizer) {}
  CodeTuple encode(const double* goal) const { return quantizer->encode(goal); }
  void encode_batch(const double* goals, int n, std::vector<CodeTuple>* out) const {
    quantizer->encode_batch(goals, n, out);
  }
  Vec decode(const CodeTuple& code) const { return quantizer->decode(code); }
  VQStats vq_stats() const { return quantizer->stats(); }
};
using TestTD3 = WithQuantizer<TD3Agent>;
using TestRIS = WithQuantizer<RISAgent>;

// make_low_level's learner with its quantizer, in the trainer's order
struct OwnedLearner {
  std::unique_ptr<GoalQuantizer> quantizer;
  std::unique_ptr<LowLevelAgent> low;
  LowLevelAgent* operator->() const { return low.get(); }
  LowLevelAgent& operator*() const { return *low; }
};
inline OwnedLearner make_learner(const EnvSpec& spec, const LowLevelSettings& s, uint64_t seed) {
  OwnedLearner l;
  l.quantizer = make_goal_quantizer(spec, s.vq, seed);
  l.low = make_low_level(spec, s, *l.quantizer);
  return l;
}

// KeyChest's shapes (envs/key_chest.h): (row, col, has_key) as observation and goal, 4 actions
inline EnvSpec grid_spec() {
  EnvSpec s;
  s.name = "grid";
  s.obs_dim = 3;
  s.goal_dim = 3;
  s.act_dim = 1;
  s.num_actions = 4;
  s.obs_offset = {6, 8, 0.5};
  s.obs_scale = {6, 8, 0.5};
  s.goal_low = {0, 0, 0};
  s.goal_high = {12, 16, 1};
  s.max_episode_steps = 50;
  s.success_threshold = 0.5;
  s.achieved_in_obs = 0;
  return s;
}

// true when a and b have the same parameters, bit for bit
inline bool same_parameters(torch::nn::Module& a, torch::nn::Module& b) {
  auto pa = a.parameters(), pb = b.parameters();
  if (pa.size() != pb.size()) return false;
  for (size_t i = 0; i < pa.size(); ++i)
    if (!torch::equal(pa[i], pb[i])) return false;
  return true;
}

}  // namespace dgrl
