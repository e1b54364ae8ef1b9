#include "envs/key_chest.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "envs/registry.h"
#include "test_util.h"

namespace dgrl {
namespace {

KeyChestEnv deterministic_env(bool random_start = false) {
  KeyChestSettings s;
  s.random_action_prob = 0;
  s.random_start = random_start;
  return KeyChestEnv(s);
}

// Steps along a path of U/D/L/R letters; returns the summed reward and the last step.
StepResult walk(KeyChestEnv& env, const std::string& path, double* total) {
  StepResult r;
  for (char c : path) {
    const int a = std::string("UDLR").find(c);
    r = env.step({static_cast<double>(a)});
    *total += r.reward;
  }
  return r;
}

TEST(KeyChest, LayoutIsHracs) {
  EXPECT_EQ(KeyChestEnv::kLayout.size(), 13u);
  for (const char* row : KeyChestEnv::kLayout) EXPECT_EQ(std::string(row).size(), 17u);
  for (int c = 0; c < 17; ++c) {
    EXPECT_TRUE(KeyChestEnv::is_wall(0, c));
    EXPECT_TRUE(KeyChestEnv::is_wall(12, c));
    // rows 3 and 9: walls at columns 0-13, the gap at 14-15
    EXPECT_EQ(KeyChestEnv::is_wall(3, c), c <= 13 || c == 16) << c;
    EXPECT_EQ(KeyChestEnv::is_wall(9, c), c <= 13 || c == 16) << c;
    // row 6: open at the key (1), at 2 and at 14-15
    EXPECT_EQ(KeyChestEnv::is_wall(6, c), c == 0 || (c >= 3 && c <= 13) || c == 16) << c;
  }
  EXPECT_EQ(std::string(KeyChestEnv::kLayout[2]).find('B'), 1u);
  EXPECT_EQ(std::string(KeyChestEnv::kLayout[6]).find('K'), 1u);
  EXPECT_EQ(std::string(KeyChestEnv::kLayout[11]).find('S'), 7u);
  EXPECT_EQ(KeyChestEnv::free_cells().size(), 128u);  // 8 open rows x 15 + 2 + 2 + 4
  EXPECT_TRUE(KeyChestEnv::is_wall(-1, 3));
  EXPECT_TRUE(KeyChestEnv::is_wall(3, 17));
}

TEST(KeyChest, SpecDeclaresDiscreteActionsAndTheTaskReward) {
  KeyChestEnv env;
  const EnvSpec& s = env.spec();
  EXPECT_EQ(s.name, "keychest");
  EXPECT_EQ(s.num_actions, 4);
  EXPECT_EQ(s.act_dim, 1);
  EXPECT_EQ(s.obs_dim, 3);
  EXPECT_EQ(s.goal_dim, 3);
  EXPECT_EQ(s.achieved_in_obs, 0);
  EXPECT_EQ(s.max_episode_steps, 500);
  EXPECT_EQ(s.success_threshold, 0.5);
  EXPECT_TRUE(s.task_reward);
  EXPECT_EQ(s.protocol.find('\n'), std::string::npos);
  EXPECT_EQ(s.protocol.rfind("keychest:", 0), 0u);
  GoalObs o = env.reset(3, ResetMode::kTrain);
  EXPECT_EQ(o.desired_goal, (Vec{2, 1, 1}));
  EXPECT_EQ(o.achieved_goal, o.observation);
  const double at[3] = {2, 1, 1}, off[3] = {2, 1, 0}, goal[3] = {2, 1, 1};
  double r[2];
  double both[6] = {at[0], at[1], at[2], off[0], off[1], off[2]};
  double goals[6] = {goal[0], goal[1], goal[2], goal[0], goal[1], goal[2]};
  env.compute_reward(both, goals, 2, r);
  EXPECT_EQ(r[0], 0.0);
  EXPECT_EQ(r[1], -1.0);
}

TEST(KeyChest, KeyThenChestEndsTheEpisodeWithOnePlusFive) {
  KeyChestEnv env = deterministic_env();
  GoalObs o = env.reset(0, ResetMode::kEval);
  EXPECT_EQ(o.observation, (Vec{11, 7, 0}));
  double total = 0;
  StepResult r = walk(env, std::string(7, 'R') + "UUUU" + std::string(13, 'L'), &total);
  EXPECT_EQ(r.obs.observation, (Vec{7, 1, 0}));
  EXPECT_EQ(total, 0.0);
  r = walk(env, "U", &total);  // the key
  EXPECT_EQ(r.reward, 1.0);
  EXPECT_EQ(r.obs.observation, (Vec{6, 1, 1}));
  r = walk(env, "DU", &total);  // back onto the key: no second reward
  EXPECT_EQ(r.reward, 0.0);
  EXPECT_EQ(total, 1.0);
  r = walk(env, "UU" + std::string(13, 'R') + "UU" + std::string(12, 'L'), &total);
  EXPECT_EQ(r.obs.observation, (Vec{2, 2, 1}));
  EXPECT_FALSE(r.terminated);
  r = walk(env, "L", &total);
  EXPECT_EQ(r.reward, 5.0);
  EXPECT_TRUE(r.terminated);
  EXPECT_FALSE(r.truncated);
  EXPECT_TRUE(r.info.is_success);
  EXPECT_EQ(r.info.distance, 0.0);
  EXPECT_EQ(total, 6.0);
  EXPECT_EQ(env.episode_steps(), 25 + 2 + 30);
  EXPECT_NE(error_of([&] { env.step({0}); }).find("after the episode ended"), std::string::npos);
}

TEST(KeyChest, ChestWithoutKeyAndWallsGiveNothing) {
  KeyChestEnv env = deterministic_env();
  env.reset(0, ResetMode::kEval);
  env.set_state(2, 2, false);
  double total = 0;
  StepResult r = walk(env, "L", &total);
  EXPECT_EQ(r.obs.observation, (Vec{2, 1, 0}));
  EXPECT_FALSE(r.terminated);
  r = walk(env, "LLD", &total);  // into the walls: stays, steps count
  EXPECT_EQ(r.obs.observation, (Vec{2, 1, 0}));
  EXPECT_EQ(total, 0.0);
  EXPECT_EQ(env.episode_steps(), 4);
  EXPECT_NE(error_of([&] { env.set_state(3, 3, false); }).find("is a wall"), std::string::npos);
}

TEST(KeyChest, RandomActionReplacesTheChosenOneAtHracsRate) {
  KeyChestSettings s;  // p = 0.25, redrawn from all four: the executed action differs 3/16
  KeyChestEnv env(s);
  env.reset(11, ResetMode::kTrain);
  const int n = 40000;
  int differs = 0;
  std::map<int, int> executed;
  for (int i = 0; i < n; ++i) {
    StepResult r = env.step({1.0});  // always "down"
    differs += env.last_action() != 1;
    ++executed[env.last_action()];
    if (r.terminated || r.truncated) env.reset(ResetMode::kTrain);
  }
  const double rate = static_cast<double>(differs) / n;
  const double sd = std::sqrt(0.1875 * 0.8125 / n);
  EXPECT_NEAR(rate, 0.1875, 5 * sd) << rate;
  for (int a : {0, 2, 3}) EXPECT_NEAR(executed[a] / static_cast<double>(n), 0.0625, 0.006) << a;
}

TEST(KeyChest, RandomStartCoversEveryFreeCellButTheLast) {
  KeyChestEnv env;
  env.reset(5, ResetMode::kTrain);
  std::set<std::array<int, 2>> seen;
  for (int i = 0; i < 20000; ++i) {
    GoalObs o = env.reset(ResetMode::kTrain);
    EXPECT_EQ(o.observation[2], 0.0);
    seen.insert({{static_cast<int>(o.observation[0]), static_cast<int>(o.observation[1])}});
  }
  const auto free = KeyChestEnv::free_cells();
  EXPECT_EQ(seen.size(), free.size() - 1);
  EXPECT_EQ(seen.count(free.back()), 0u);
  EXPECT_EQ(free.back(), (std::array<int, 2>{{11, 15}}));
  EXPECT_EQ(seen.count(KeyChestEnv::kKey), 1u);
}

TEST(KeyChest, SeededEpisodesRepeatAndTheRngStateRestores) {
  auto run = [](KeyChestEnv& env, uint64_t seed) {
    std::vector<Vec> trace;
    trace.push_back(env.reset(seed, ResetMode::kTrain).observation);
    for (int i = 0; i < 300; ++i)
      trace.push_back(env.step({static_cast<double>(i % 4)}).obs.observation);
    return trace;
  };
  KeyChestEnv a, b;
  EXPECT_EQ(run(a, 7), run(b, 7));
  EXPECT_NE(run(a, 7), run(b, 8));
  a.reset(9, ResetMode::kTrain);
  const std::string st = a.rng_state();
  const Vec first = a.reset(ResetMode::kTrain).observation;
  a.set_rng_state(st);
  EXPECT_EQ(a.reset(ResetMode::kTrain).observation, first);
  EXPECT_NE(error_of([&] { a.set_rng_state("garbage"); }), "");
}

TEST(KeyChest, TruncatesAtTheStepLimitAndChecksActions) {
  KeyChestEnv env = deterministic_env();
  EXPECT_NE(error_of([&] { env.step({0}); }).find("before reset"), std::string::npos);
  env.reset(0, ResetMode::kEval);
  for (const Vec& bad : {Vec{4}, Vec{-1}, Vec{1.5}, Vec{0, 1}, Vec{NAN}})
    EXPECT_NE(error_of([&] { env.step(bad); }).find("keychest: "), std::string::npos);
  StepResult r;
  for (int i = 0; i < 500; ++i) {
    ASSERT_FALSE(r.truncated) << i;
    r = env.step({1});
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
}

TEST(KeyChest, RegisteredWithTwoProtocols) {
  EXPECT_EQ(env_protocols("keychest"), (std::vector<std::string>{"hrac", "fixed-start"}));
  EnvOptions fixed;
  fixed.protocol = "fixed-start";
  auto env = make_env("keychest", fixed);
  EXPECT_EQ(env->reset(4, ResetMode::kTrain).observation, (Vec{11, 7, 0}));
  EXPECT_NE(env->spec().protocol.find("start (11, 7)"), std::string::npos);
  EnvOptions bad;
  bad.protocol = "dhrl";
  EXPECT_NE(error_of([&] { make_env("keychest", bad); }).find("valid: hrac, fixed-start"),
            std::string::npos);
  bad = {};
  bad.maze_file = "x.yaml";
  EXPECT_NE(error_of([&] { make_env("keychest", bad); }).find("no maze file"), std::string::npos);
}

TEST(KeyChest, PictureShowsWallsKeyAndAgent) {
  KeyChestEnv env = deterministic_env();
  env.reset(0, ResetMode::kEval);
  Picture p = env.picture(8);
  EXPECT_EQ(p.width, 17 * 8);
  EXPECT_EQ(p.height, 13 * 8);
  EXPECT_EQ(p.at(4, 4), (Rgb{{70, 70, 85}}));                    // wall (0, 0)
  EXPECT_EQ(p.at(7 * 8 + 4, 11 * 8 + 4), (Rgb{{210, 40, 40}}));  // agent at (11, 7)
  EXPECT_EQ(p.at(1 * 8 + 4, 6 * 8 + 4), (Rgb{{230, 190, 0}}));   // key at (6, 1)
  env.set_state(7, 1, false);
  double total = 0;
  walk(env, "U", &total);
  EXPECT_EQ(env.picture(8).at(1 * 8 + 1, 6 * 8 + 1), (Rgb{{235, 235, 228}}));  // key taken
}

}  // namespace
}  // namespace dgrl
