#pragma once
// Fixtures of the learner tests (tests/learning): small settings that every learner accepts, and
// parameter-by-parameter equality of two networks.
#include <torch/torch.h>

#include <string>

#include "learning/low_level.h"

namespace dgrl {

// A learner of `algo` (td3, sac, ris) small enough for the toy task (toy_spec2d, toy_batch):
// 32-wide networks, 8 codes per group, dead-code restarts every 3 updates, RIS's pi_H with 4
// imagined subgoals per state (TD3 ignores the RIS fields).
inline LowLevelSettings tiny_learner(const std::string& algo, bool bottleneck) {
  LowLevelSettings s;
  s.algo = algo;
  s.bottleneck = bottleneck;
  s.td3.hidden = {32, 32};
  s.td3.batch_size = 16;
  s.vq.hidden = {16};
  s.vq.codes = 8;
  s.vq.restart_interval = 3;
  s.ris.high_hidden = {32, 32};
  s.ris.n_ensemble = 4;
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
