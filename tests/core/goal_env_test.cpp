#include "core/goal_env.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_util.h"

namespace dgrl {
namespace {

EnvSpec discrete_spec() {
  EnvSpec s;
  s.name = "grid";
  s.act_dim = 1;
  s.num_actions = 4;
  s.goal_dim = 2;
  s.success_threshold = 0.5;
  return s;
}

TEST(GoalEnv, DiscreteActionIsOneIntegralIndex) {
  const EnvSpec s = discrete_spec();
  EXPECT_EQ(discrete_action(s, {0.0}), 0);
  EXPECT_EQ(discrete_action(s, {3.0}), 3);
  for (double bad : {-1.0, 4.0, 1.5, std::nan(""), HUGE_VAL})
    EXPECT_EQ(error_of([&] { discrete_action(s, {bad}); }).rfind("grid: action ", 0), 0u) << bad;
  EXPECT_NE(error_of([&] { discrete_action(s, {1.0, 2.0}); }).find("one value"), std::string::npos);
}

TEST(GoalEnv, SpecDefaultsAreContinuousWithGoalRewards) {
  EnvSpec s;
  EXPECT_EQ(s.num_actions, 0);
  EXPECT_FALSE(s.task_reward);
  const EnvSpec d = discrete_spec();
  const double at[2] = {1, 1}, goal[2] = {1, 1.4}, far[2] = {3, 1};
  EXPECT_EQ(goal_reward(d, at, goal), 0.0);
  EXPECT_EQ(goal_reward(d, far, goal), -1.0);
}

TEST(GoalEnv, TheReachTestCanCompareLeadingComponentsEachOnItsOwn) {
  EnvSpec s = discrete_spec();
  s.goal_dim = 3;  // (row, col, has_key), as KeyChest
  const double at[3] = {2, 1, 0}, goal[3] = {2.4, 1.4, 1};
  EXPECT_EQ(goal_reward(s, at, goal), -1.0);            // Euclidean over all three
  EXPECT_EQ(goal_reward(s, at, goal, 2, false), -1.0);  // sqrt(0.32) > 0.5
  EXPECT_EQ(goal_reward(s, at, goal, 2, true), 0.0);    // 0.4 and 0.4, each <= 0.5
  EXPECT_EQ(goal_reward(s, at, goal, 0, true), -1.0);   // has_key off by 1
  const double off[3] = {2.6, 1, 0};
  EXPECT_EQ(goal_reward(s, at, off, 2, true), -1.0);
  s.sparse_reward = false;
  EXPECT_DOUBLE_EQ(goal_reward(s, at, goal, 2, true), -std::sqrt(0.32));
}

}  // namespace
}  // namespace dgrl
