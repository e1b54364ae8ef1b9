#pragma once
// Helpers shared by the test folders (tests/ is on every test executable's include path).
#include <functional>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/goal_env.h"
#include "core/rng.h"

namespace dgrl {

// The message of the dgrl::Error that f throws, or "" if it throws none.
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// Occurrences of `what` in `text` (overlapping ones too).
inline int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The text of every element `<tag ...>...</tag>` of an XML/SVG document.
inline std::vector<std::string> elements(const std::string& xml, const std::string& tag) {
  std::vector<std::string> out;
  const std::string open = "<" + tag + " ", close = "</" + tag + ">";
  for (size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
    const size_t end = xml.find(close, at);
    out.push_back(end == std::string::npos ? xml.substr(at) : xml.substr(at, end - at));
  }
  return out;
}

// The learner tests' toy task: 2-D positions as goals in [-extent, extent]^2, the achieved goal
// at obs[0:2] (as in every env of the project) beside two velocity-like entries, 2-D actions.
inline EnvSpec toy_spec2d(double extent = 5) {
  EnvSpec s;
  s.name = "toy";
  s.obs_dim = 4;
  s.goal_dim = 2;
  s.act_dim = 2;
  s.obs_scale = {extent, extent, 3, 3};
  s.obs_offset = {0, 0, 0, 0};
  s.goal_low = {-extent, -extent};
  s.goal_high = {extent, extent};
  s.max_episode_steps = 50;
  s.success_threshold = 0.5;
  return s;
}

// Observations, desired goals and rewards of `episodes` training episodes of `steps` steps, each
// action drawn by action(rng) from one fixed stream; the first reset is seeded when `seeded`
// (otherwise the env goes on from its own state). Two envs that trace the same list behaved the
// same bit for bit.
template <class Action>
std::vector<Vec> recorded_rollout(GoalEnv& env, uint64_t seed, int episodes, int steps, bool seeded,
                                  Action action) {
  Rng act(99);
  std::vector<Vec> out;
  for (int e = 0; e < episodes; ++e) {
    GoalObs o =
        (seeded && e == 0) ? env.reset(seed, ResetMode::kTrain) : env.reset(ResetMode::kTrain);
    out.push_back(o.observation);
    out.push_back(o.desired_goal);
    for (int t = 0; t < steps; ++t) {
      StepResult r = env.step(action(act));
      out.push_back(r.obs.observation);
      out.push_back({r.reward});
    }
  }
  return out;
}

}  // namespace dgrl
