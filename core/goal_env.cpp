#include "core/goal_env.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace dgrl {

bool GoalBox::contains(const double* goal) const {
  for (size_t k = 0; k < low.size(); ++k)
    if (goal[k] < low[k] || goal[k] > high[k]) return false;
  return true;
}

bool is_held_out(const EnvSpec& spec, const double* goal) {
  for (const auto& b : spec.held_out_goals)
    if (b.contains(goal)) return true;
  return false;
}

double goal_reward(const EnvSpec& spec, const double* achieved, const double* desired) {
  return goal_reward(spec, achieved, desired, 0, false);
}

double goal_reward(const EnvSpec& spec, const double* achieved, const double* desired, int dims,
                   bool per_component) {
  const int n = dims > 0 && dims < spec.goal_dim ? dims : spec.goal_dim;
  const int part = spec.goal_part_dim > 0 ? spec.goal_part_dim : n;
  double d = 0, worst = 0;
  for (int p0 = 0; p0 < n; p0 += part) {
    double d2 = 0;
    for (int k = p0; k < std::min(n, p0 + part); ++k) {
      double e = achieved[k] - desired[k];
      d2 += e * e;
      worst = std::max(worst, std::abs(e));
    }
    d = std::max(d, std::sqrt(d2));
  }
  if (spec.sparse_reward) return (per_component ? worst : d) <= spec.success_threshold ? 0.0 : -1.0;
  return -d;
}

void GoalEnv::compute_reward(const double* achieved, const double* desired, int n,
                             double* out) const {
  const EnvSpec& s = spec();
  for (int i = 0; i < n; ++i)
    out[i] = goal_reward(s, achieved + i * s.goal_dim, desired + i * s.goal_dim);
}

int discrete_action(const EnvSpec& spec, const Vec& action) {
  const std::string n = std::to_string(spec.num_actions);
  if (action.size() != 1) {
    throw Error(spec.name + ": a discrete action is one value (the index 0.." + n + "-1), got " +
                std::to_string(action.size()) + " values");
  }
  const double a = action[0];
  // a fractional or out-of-range index is a caller's bug (e.g. a continuous policy's output),
  // never something to round silently
  if (!(a >= 0) || a >= spec.num_actions || a != std::floor(a)) {
    throw Error(spec.name + ": action " + std::to_string(a) + " is not an action index 0.." + n +
                "-1 (pass an integral value)");
  }
  return static_cast<int>(a);
}

}  // namespace dgrl
