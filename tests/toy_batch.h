#pragma once
// The learner tests' batch on toy_spec2d's shapes (test_util.h): 4-d observations whose first two
// entries are the achieved goal, 2-d goals and actions, rewards in [-1, 0].
#include <vector>

#include "core/rng.h"
#include "learning/replay_buffer.h"

namespace dgrl {

// n random transitions; with_candidates: RIS's subgoal candidates too (states drawn like the
// observations, their goals the states' achieved x, y), drawn after the rest.
inline Batch toy_batch(Rng& rng, int n, bool with_candidates = false) {
  Batch b;
  b.n = n;
  auto fill = [&](std::vector<float>& v, size_t k, double lo, double hi) {
    v.resize(k);
    for (auto& x : v) x = static_cast<float>(rng.uniform(lo, hi));
  };
  fill(b.obs, n * 4, -5, 5);
  fill(b.next_obs, n * 4, -5, 5);
  fill(b.goal, n * 2, -5, 5);
  fill(b.action, n * 2, -1, 1);
  fill(b.reward, n, -1, 0);
  if (with_candidates) {
    fill(b.cand_obs, n * 4, -5, 5);
    b.cand_goal.resize(n * 2);
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < 2; ++k) b.cand_goal[i * 2 + k] = b.cand_obs[i * 4 + k];
  }
  return b;
}

}  // namespace dgrl
