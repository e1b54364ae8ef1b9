#include "core/goal_env.h"

#include <cmath>

namespace dgrl {

double goal_reward(const EnvSpec& spec, const double* achieved, const double* desired) {
  double d2 = 0;
  for (int k = 0; k < spec.goal_dim; ++k) {
    double e = achieved[k] - desired[k];
    d2 += e * e;
  }
  double d = std::sqrt(d2);
  if (spec.sparse_reward) return d <= spec.success_threshold ? 0.0 : -1.0;
  return -d;
}

void GoalEnv::compute_reward(const double* achieved, const double* desired, int n,
                             double* out) const {
  const EnvSpec& s = spec();
  for (int i = 0; i < n; ++i)
    out[i] = goal_reward(s, achieved + i * s.goal_dim, desired + i * s.goal_dim);
}

}  // namespace dgrl
