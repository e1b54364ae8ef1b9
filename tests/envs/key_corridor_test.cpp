#include "envs/key_corridor.h"

#include <gtest/gtest.h>

#include <deque>
#include <map>
#include <set>
#include <string>

#include "envs/registry.h"
#include "test_util.h"

namespace dgrl {
namespace {

// Drives a KeyCorridor episode to the ball through env.step alone, as a player would: take the
// key, unlock the door, put the key down, take the ball. Walking plans a shortest path over
// cells the agent can enter (empty, any unlocked door: closed ones are toggled open on the way)
// and turns to face each next cell. Returns false when some leg has no path (an unsolvable
// level), else the last step.
class Player {
 public:
  explicit Player(KeyCorridorEnv& env) : env_(env) {}

  bool solve(StepResult* last) {
    const KeyCorridorLevel& L = env_.level();
    if (!face(L.key) || !act(kMgPickup) || env_.world().carrying.type != kMgKey) return false;
    if (!face(L.door) || !act(kMgToggle)) return false;
    if (env_.world().at(L.door[0], L.door[1]).state != kMgOpen) return false;
    // put the key on an empty cell beside the agent
    bool dropped = false;
    for (int turn = 0; turn < 4 && !dropped; ++turn) {
      const auto f = env_.world().front();
      if (env_.world().empty(f[0], f[1])) {
        dropped = act(kMgDrop) && env_.world().carrying.type == kMgEmpty;
      } else if (!act(kMgLeft)) {
        return false;
      }
    }
    if (!dropped || !face(L.ball)) return false;
    *last = last_;
    return act(kMgPickup) && (*last = last_, last_.terminated);
  }
  int steps() const { return env_.world().step_count; }

 private:
  bool act(int a) {
    if (last_.terminated || last_.truncated) return false;
    last_ = env_.step({static_cast<double>(a)});
    return true;
  }
  static bool enterable(const MgCell& c) {
    return c.type == kMgEmpty || (c.type == kMgDoor && c.state != kMgLocked);
  }

  // Walks next to `target` and turns to face it.
  bool face(std::array<int, 2> target) {
    const MiniGridWorld& w = env_.world();
    std::map<std::array<int, 2>, std::array<int, 2>> parent;
    std::deque<std::array<int, 2>> q = {{{w.agent_x, w.agent_y}}};
    parent[q.front()] = q.front();
    std::array<int, 2> end{{-1, -1}};
    while (!q.empty()) {
      const auto c = q.front();
      q.pop_front();
      if (std::abs(c[0] - target[0]) + std::abs(c[1] - target[1]) == 1) {
        end = c;
        break;
      }
      for (const auto& d : kMgDirVec) {
        const std::array<int, 2> n{{c[0] + d[0], c[1] + d[1]}};
        if (!w.inside(n[0], n[1]) || parent.count(n) || !enterable(w.at(n[0], n[1]))) continue;
        parent[n] = c;
        q.push_back(n);
      }
    }
    if (end[0] < 0) return false;
    std::vector<std::array<int, 2>> path;
    for (auto c = end; c != parent[c]; c = parent[c]) path.insert(path.begin(), c);
    for (const auto& c : path) {
      if (!turn_to(c)) return false;
      if (w.at(c[0], c[1]).type == kMgDoor && w.at(c[0], c[1]).state == kMgClosed &&
          !act(kMgToggle))
        return false;
      if (!act(kMgForward) || w.agent_x != c[0] || w.agent_y != c[1]) return false;
    }
    return turn_to(target);
  }
  bool turn_to(std::array<int, 2> c) {
    const MiniGridWorld& w = env_.world();
    for (int k = 0; k < 4; ++k) {
      if (w.front() == c) return true;
      if (!act(kMgRight)) return false;
    }
    return w.front() == c;
  }

  KeyCorridorEnv& env_;
  StepResult last_;
};

TEST(KeyCorridor, SpecIsMiniGridsS4R3) {
  KeyCorridorEnv env;
  const EnvSpec& s = env.spec();
  EXPECT_EQ(s.name, "minigrid-keycorridor-s4r3");
  EXPECT_EQ(s.obs_dim, 148);
  EXPECT_EQ(s.num_actions, 7);
  EXPECT_EQ(s.act_dim, 1);
  EXPECT_EQ(s.goal_dim, 2);
  EXPECT_EQ(s.max_episode_steps, 480);  // 30 * 4^2
  EXPECT_TRUE(s.task_reward);
  EXPECT_EQ(s.obs_scale.size(), 148u);
  EXPECT_EQ(s.goal_high, (Vec{9, 9}));
  EXPECT_EQ(s.protocol.find('\n'), std::string::npos);
  EXPECT_EQ(s.protocol.rfind("minigrid-keycorridor-s4r3:", 0), 0u);
  GoalObs o = env.reset(0, ResetMode::kTrain);
  EXPECT_EQ(o.observation.size(), 148u);
  EXPECT_EQ(o.observation[147], env.world().dir);
  EXPECT_EQ(o.achieved_goal, (Vec{1.0 * env.world().agent_x, 1.0 * env.world().agent_y}));
  EXPECT_EQ(o.desired_goal, (Vec{1.0 * env.level().ball[0], 1.0 * env.level().ball[1]}));
  EXPECT_EQ(env.mission(), "pick up the " + mg_color_name(env.level().ball_color) + " ball");
  auto reg = make_env("minigrid-keycorridor-s4r3");
  EXPECT_EQ(reg->spec().obs_dim, 148);
  EXPECT_TRUE(env_protocols("minigrid-keycorridor-s4r3").empty());
}

TEST(KeyCorridor, LevelsHaveMiniGridsLayout) {
  Rng rng(0);
  std::set<int> locked_rows, key_rows, colors;
  for (int seed = 0; seed < 300; ++seed) {
    KeyCorridorLevel L = generate_key_corridor({}, rng);
    const MiniGridWorld& w = L.world;
    ASSERT_EQ(w.width, 10);
    ASSERT_EQ(w.height, 10);
    for (int k = 0; k < 10; ++k) {  // the outer wall
      EXPECT_EQ(w.at(k, 0), kMgWallCell);
      EXPECT_EQ(w.at(k, 9), kMgWallCell);
      EXPECT_EQ(w.at(0, k), kMgWallCell);
      EXPECT_EQ(w.at(9, k), kMgWallCell);
    }
    for (int y : {3, 6})  // the hallway: the middle column's walls between rooms are gone
      for (int x : {4, 5}) EXPECT_TRUE(w.empty(x, y) || (w.agent_x == x && w.agent_y == y));
    EXPECT_EQ(L.door[0], 6);
    EXPECT_EQ(L.door[1] / 3, L.locked_row);
    EXPECT_EQ(w.at(L.door[0], L.door[1]), (MgCell{kMgDoor, L.door_color, kMgLocked}));
    EXPECT_TRUE(L.ball[0] >= 7 && L.ball[0] <= 8 && L.ball[1] / 3 == L.locked_row);
    EXPECT_EQ(w.at(L.ball[0], L.ball[1]), (MgCell{kMgBall, L.ball_color, 0}));
    EXPECT_TRUE(L.key[0] >= 1 && L.key[0] <= 2);
    EXPECT_EQ(w.at(L.key[0], L.key[1]), (MgCell{kMgKey, L.door_color, 0}));
    EXPECT_TRUE(w.agent_x >= 4 && w.agent_x <= 5 && w.agent_y >= 3 && w.agent_y <= 6);
    // placed facing an empty cell or a wall; connect_all, which runs later, may put a door there
    const auto f = w.front();
    const uint8_t t = w.at(f[0], f[1]).type;
    EXPECT_TRUE(t == kMgEmpty || t == kMgWall || t == kMgDoor);
    int locked = 0, doors = 0;
    for (const MgCell& c : w.cells) {
      locked += c.type == kMgDoor && c.state == kMgLocked;
      doors += c.type == kMgDoor && c.state == kMgClosed;
    }
    EXPECT_EQ(locked, 1);
    EXPECT_EQ(doors, L.extra_doors);
    EXPECT_GE(doors, 2);  // the left column and the right column's other rooms need doors
    locked_rows.insert(L.locked_row);
    key_rows.insert(L.key[1] / 3);
    colors.insert(L.door_color);
  }
  EXPECT_EQ(locked_rows.size(), 3u);
  EXPECT_EQ(key_rows.size(), 3u);
  EXPECT_EQ(colors.size(), 6u);
}

TEST(KeyCorridor, EveryOneOfTheFirstThousandSeedsIsSolvable) {
  KeyCorridorEnv env;
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    env.reset(seed, ResetMode::kTrain);
    Player p(env);
    StepResult last;
    ASSERT_TRUE(p.solve(&last)) << "seed " << seed << " after " << p.steps() << " steps";
    EXPECT_TRUE(last.info.is_success);
    EXPECT_DOUBLE_EQ(last.reward, 1.0 - 0.9 * p.steps() / 480.0) << seed;
    EXPECT_LT(p.steps(), 120) << seed;
  }
}

TEST(KeyCorridor, SeedsRepeatLevelsAndTheRngStateRestores) {
  KeyCorridorEnv a, b;
  EXPECT_EQ(a.reset(42, ResetMode::kTrain).observation, b.reset(42, ResetMode::kTrain).observation);
  EXPECT_EQ(a.world().cells, b.world().cells);
  int differ = 0;
  for (uint64_t s = 0; s < 20; ++s) {
    a.reset(s, ResetMode::kTrain);
    b.reset(s + 100, ResetMode::kTrain);
    differ += a.world().cells != b.world().cells;
  }
  EXPECT_GE(differ, 18);
  a.reset(5, ResetMode::kTrain);
  const std::string st = a.rng_state();
  a.reset(ResetMode::kTrain);
  const auto cells = a.world().cells;
  a.set_rng_state(st);
  a.reset(ResetMode::kEval);
  EXPECT_EQ(a.world().cells, cells);
}

TEST(KeyCorridor, TruncatesAtMaxStepsWithoutReward) {
  KeyCorridorEnv env;
  env.reset(3, ResetMode::kTrain);
  EXPECT_NE(error_of([&] { env.step({7}); }).find("not an action index 0..7-1"), std::string::npos);
  StepResult r;
  for (int i = 0; i < 480; ++i) {
    ASSERT_FALSE(r.truncated);
    r = env.step({static_cast<double>(kMgDone)});
    EXPECT_EQ(r.reward, 0.0);
  }
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_NE(error_of([&] { env.step({0}); }).find("after the episode ended"), std::string::npos);
}

TEST(KeyCorridor, PictureDrawsTheGrid) {
  KeyCorridorEnv env;
  env.reset(1, ResetMode::kTrain);
  Picture p = env.picture(16);
  EXPECT_EQ(p.width, 160);
  EXPECT_EQ(p.height, 160);
  EXPECT_EQ(p.at(8, 8), (Rgb{{100, 100, 100}}));  // wall (0, 0)
  const auto& b = env.level().ball;
  EXPECT_EQ(p.at(b[0] * 16 + 8, b[1] * 16 + 8), mg_rgb(env.level().ball_color));
  const auto& w = env.world();
  EXPECT_EQ(p.at(w.agent_x * 16 + 8, w.agent_y * 16 + 8), (Rgb{{255, 0, 0}}));
}

}  // namespace
}  // namespace dgrl
