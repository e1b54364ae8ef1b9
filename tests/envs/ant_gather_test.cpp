// AntGather against the facts of HRAC's envs/gather_env.py and rllab's GatherEnv (listed in
// envs/ant_gather.h): the layout, the catch rewards, the range sensors, seeding and the time limit.
#include "envs/ant_gather.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>
#include <string>
#include <utility>

#include "core/rng.h"
#include "envs/registry.h"
#include "test_util.h"

namespace dgrl {
namespace {

constexpr int kAnt = 29;  // qpos[0:15] + qvel[0:14], then 10 apple and 10 bomb readings, time

// Puts the torso at (x, y) with the given heading (a pure yaw), at rest.
void pose(AntGatherEnv& env, double x, double y, double yaw = 0) {
  mjData* d = env.data();
  d->qpos[0] = x;
  d->qpos[1] = y;
  d->qpos[3] = std::cos(0.5 * yaw);
  d->qpos[4] = d->qpos[5] = 0;
  d->qpos[6] = std::sin(0.5 * yaw);
  for (int i = 0; i < env.model()->nv; ++i) d->qvel[i] = 0;
  mj_forward(env.model(), d);
}

Vec zero_action() { return Vec(8, 0.0); }

TEST(AntGather, SettingsAreHracs) {
  const AntGatherSettings s;
  EXPECT_EQ(s.n_apples, 8);
  EXPECT_EQ(s.n_bombs, 8);
  EXPECT_EQ(s.activity_range, 10);
  EXPECT_DOUBLE_EQ(s.robot_object_spacing, 2.0);
  EXPECT_DOUBLE_EQ(s.catch_range, 1.0);
  EXPECT_EQ(s.n_bins, 10);
  EXPECT_DOUBLE_EQ(s.sensor_range, 6.0);
  EXPECT_DOUBLE_EQ(s.sensor_span, 2 * M_PI);
  EXPECT_EQ(s.max_episode_steps, 500);
  AntGatherSettings bad;
  bad.activity_range = 7;
  EXPECT_NE(error_of([&] { AntGatherEnv e(bad); }).find("activity_range"), std::string::npos);
  bad = {};
  bad.activity_range = 2;  // 4 cells, one of them the origin
  EXPECT_NE(error_of([&] { AntGatherEnv e(bad); }).find("do not fit"), std::string::npos);
}

TEST(AntGather, LayoutIsHracsGrid) {
  AntGatherEnv env;
  // HRAC's walls: border boxes centred at +-11, 1 m thick, so the arena's outer bounds are 11.5
  const MazeSpec* m = env.maze();
  ASSERT_NE(m, nullptr);
  EXPECT_DOUBLE_EQ(m->bounds().x_min, -11.5);
  EXPECT_DOUBLE_EQ(m->bounds().y_max, 11.5);
  EXPECT_TRUE(m->is_wall_cell(m->cell_of(11, 0)[0], m->cell_of(11, 0)[1]));
  EXPECT_TRUE(m->point_free(10.0, -10.0, 0.25));
  EXPECT_FALSE(m->point_free(10.4, 0.0, 0.25));
  std::set<double> coords;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    GoalObs o = env.reset(seed, ResetMode::kTrain);
    EXPECT_LE(std::abs(o.achieved_goal[0]), 0.1);  // start U(-0.1, 0.1)^2
    EXPECT_LE(std::abs(o.achieved_goal[1]), 0.1);
    const auto& obj = env.objects();
    ASSERT_EQ(obj.size(), 16u);
    std::set<std::pair<double, double>> cells;
    for (size_t i = 0; i < obj.size(); ++i) {
      EXPECT_EQ(obj[i].apple, i < 8) << "apples are drawn first";
      for (double v : {obj[i].x, obj[i].y}) {
        EXPECT_EQ(v, 2 * std::round(v / 2)) << "on the even integers";
        EXPECT_GE(v, -10);
        EXPECT_LE(v, 8);  // numpy's randint(-5, 5) never gives 5
        coords.insert(v);
      }
      EXPECT_GE(obj[i].x * obj[i].x + obj[i].y * obj[i].y, 4.0) << "robot_object_spacing 2";
      EXPECT_TRUE(m->point_free(obj[i].x, obj[i].y, 0.4)) << "inside the walls";
      cells.insert({obj[i].x, obj[i].y});
    }
    EXPECT_EQ(cells.size(), 16u) << "distinct cells";
  }
  EXPECT_EQ(coords.size(), 10u);  // every value of {-10, ..., 8} occurs over 20 layouts
  // Without a seed the stream goes on: a new layout
  env.reset(5, ResetMode::kTrain);
  const auto first = env.objects();
  env.reset(ResetMode::kEval);
  bool differs = false;
  for (size_t i = 0; i < first.size(); ++i)
    differs = differs || first[i].x != env.objects()[i].x || first[i].y != env.objects()[i].y;
  EXPECT_TRUE(differs);
}

TEST(AntGather, AppleIsPlusOneBombMinusOneAndBothGo) {
  AntGatherEnv env;
  env.reset(3, ResetMode::kTrain);
  const AntGatherObject apple = env.objects()[0], bomb = env.objects()[8];
  ASSERT_TRUE(apple.apple);
  ASSERT_FALSE(bomb.apple);
  auto present = [&](const AntGatherObject& o) {
    return std::any_of(env.objects().begin(), env.objects().end(),
                       [&](const AntGatherObject& p) { return p.x == o.x && p.y == o.y; });
  };
  pose(env, apple.x - 0.3, apple.y);
  StepResult r = env.step(zero_action());
  EXPECT_EQ(r.reward, 1.0);
  EXPECT_EQ(env.objects().size(), 15u);
  EXPECT_FALSE(present(apple)) << "taken apples do not respawn";
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.info.is_success);
  r = env.step(zero_action());  // nothing left in range
  EXPECT_EQ(r.reward, 0.0);
  pose(env, bomb.x, bomb.y + 0.3);
  r = env.step(zero_action());
  EXPECT_EQ(r.reward, -1.0);
  EXPECT_EQ(env.objects().size(), 14u);
  EXPECT_FALSE(present(bomb));
  // catch_range 1, strict: 1.2 away is not caught; two apples in range count twice
  pose(env, 0, 0);
  env.set_objects({{1.2, 0, true}, {-0.5, 0, true}, {0, 0.5, true}});
  r = env.step(zero_action());
  EXPECT_EQ(r.reward, 2.0);
  ASSERT_EQ(env.objects().size(), 1u);
  EXPECT_EQ(env.objects()[0].x, 1.2);
  // the last object ends the episode (HRAC's done = no objects left)
  pose(env, 1.2, 0.3);
  r = env.step(zero_action());
  EXPECT_EQ(r.reward, 1.0);
  EXPECT_TRUE(r.terminated);
}

TEST(AntGather, SensorsAreRllabReadings) {
  AntGatherEnv env;
  env.reset(1, ResetMode::kTrain);
  const double x = 0.05, y = -0.02;
  pose(env, x, y);  // heading 0
  EXPECT_EQ(AntGatherEnv::heading(env.data()->qpos + 3), 0.0);
  auto apples = [&](const GoalObs& o) {
    return Vec(&o.observation[kAnt], &o.observation[kAnt + 10]);
  };
  auto bombs = [&](const GoalObs& o) {
    return Vec(&o.observation[kAnt + 10], &o.observation[kAnt + 20]);
  };
  // Straight ahead at d = 3: angle 0, bin int((0 + pi) / (2 pi / 10)) = 5, reading 1 - 3 / 6
  env.set_objects({{x + 3, y, true}});
  GoalObs o = env.observe();
  Vec expect(10, 0.0);
  expect[5] = 0.5;
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(apples(o)[b], expect[b], 1e-12) << b;
  EXPECT_EQ(bombs(o), Vec(10, 0.0));
  // Left (pi / 2): bin 7; right (-pi / 2) for a bomb: bin 2; beyond sensor_range 6: nothing;
  // exactly behind (pi) would be bin 10 in rllab (an IndexError): the last bin here
  env.set_objects({{x, y + 2, true}, {x, y - 4, false}, {x + 6.5, y, true}, {x - 5, y, true}});
  o = env.observe();
  expect.assign(10, 0.0);
  expect[7] = 1 - 2.0 / 6;
  expect[9] = 1 - 5.0 / 6;
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(apples(o)[b], expect[b], 1e-12) << b;
  expect.assign(10, 0.0);
  expect[2] = 1 - 4.0 / 6;
  for (int b = 0; b < 10; ++b) EXPECT_NEAR(bombs(o)[b], expect[b], 1e-12) << b;
  // Occlusion: the nearer apple of a bin wins; an apple does not hide a bomb
  env.set_objects({{x + 4, y + 1, true}, {x + 2, y + 0.5, true}, {x + 4.8, y + 1.2, false}});
  o = env.observe();
  EXPECT_NEAR(apples(o)[5], 1 - std::hypot(2, 0.5) / 6, 1e-12);
  EXPECT_NEAR(bombs(o)[5], 1 - std::hypot(4.8, 1.2) / 6, 1e-12);
  // The bins turn with the torso: heading pi / 2, objects 0.3 rad left and right of it
  pose(env, x, y, M_PI / 2);
  EXPECT_NEAR(AntGatherEnv::heading(env.data()->qpos + 3), M_PI / 2, 1e-12);
  const double h = M_PI / 2;
  env.set_objects({{x + 3 * std::cos(h + 0.3), y + 3 * std::sin(h + 0.3), true},
                   {x + 3 * std::cos(h - 0.3), y + 3 * std::sin(h - 0.3), false}});
  o = env.observe();
  EXPECT_NEAR(apples(o)[5], 0.5, 1e-12);  // (0.3 + pi) / (pi / 5) = 5.48
  EXPECT_NEAR(bombs(o)[4], 0.5, 1e-12);   // (-0.3 + pi) / (pi / 5) = 4.52
  // rllab's default span pi sees nothing behind
  AntGatherSettings s;
  s.sensor_span = M_PI;
  double a[10], b[10];
  AntGatherEnv::readings(s, {{-3, 0.1, true}, {3, 0, true}}, 0, 0, 0, a, b);
  EXPECT_EQ(std::count(a, a + 10, 0.0), 9);
  EXPECT_NEAR(a[5], 0.5, 1e-12);
}

TEST(AntGather, SameSeedSameLayoutAndObservations) {
  AntGatherEnv a, b;
  auto run = [](AntGatherEnv& env, uint64_t seed, std::vector<Vec>* obs, double* ret) {
    obs->push_back(env.reset(seed, ResetMode::kTrain).observation);
    Rng r(11);
    for (int t = 0; t < 60; ++t) {
      Vec act(8);
      for (auto& v : act) v = r.uniform(-1, 1);
      StepResult s = env.step(act);
      obs->push_back(s.obs.observation);
      *ret += s.reward;
    }
  };
  std::vector<Vec> oa, ob;
  double ra = 0, rb = 0;
  run(a, 7, &oa, &ra);
  run(b, 7, &ob, &rb);
  EXPECT_EQ(oa, ob);  // bitwise
  EXPECT_EQ(ra, rb);
  a.reset(7, ResetMode::kTrain);
  b.reset(8, ResetMode::kTrain);
  bool differs = false;
  for (size_t i = 0; i < a.objects().size(); ++i)
    differs =
        differs || a.objects()[i].x != b.objects()[i].x || a.objects()[i].y != b.objects()[i].y;
  EXPECT_TRUE(differs);
  // the saved streams give the next episode again
  const std::string st = a.rng_state();
  const Vec next = a.reset(ResetMode::kTrain).observation;
  const auto layout = a.objects();
  b.set_rng_state(st);
  EXPECT_EQ(b.reset(ResetMode::kTrain).observation, next);
  for (size_t i = 0; i < layout.size(); ++i) EXPECT_EQ(b.objects()[i].x, layout[i].x);
  EXPECT_NE(error_of([&] { b.set_rng_state("garbage"); }), "");
}

TEST(AntGather, TruncatesAtFiveHundredSteps) {
  AntGatherEnv env;
  env.reset(2, ResetMode::kEval);
  StepResult r;
  for (int t = 1; t <= 500; ++t) {
    r = env.step(zero_action());
    ASSERT_EQ(r.truncated, t == 500) << t;
    ASSERT_FALSE(r.terminated);
    ASSERT_EQ(r.reward, 0.0);  // a still ant catches nothing: objects are >= 2 away
    ASSERT_FALSE(r.info.is_success);
  }
  EXPECT_DOUBLE_EQ(r.obs.observation.back(), 5.0);  // 0.01 t
  EXPECT_EQ(r.info.distance, 0.0);
  EXPECT_EQ(env.episode_steps(), 500);
}

TEST(AntGather, RegisteredWithTheObservationItsSpecSays) {
  const auto names = env_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "antgather"), names.end());
  EXPECT_TRUE(env_protocols("antgather").empty());
  EnvOptions bad;
  bad.protocol = "hrac";
  EXPECT_NE(error_of([&] { make_env("antgather", bad); }).find("no protocol"), std::string::npos);
  auto env = make_env("antgather");
  const EnvSpec& s = env->spec();
  EXPECT_EQ(s.name, "antgather");
  EXPECT_EQ(s.obs_dim, 50);
  EXPECT_EQ(s.goal_dim, 2);
  EXPECT_EQ(s.act_dim, 8);
  EXPECT_EQ(s.max_episode_steps, 500);
  EXPECT_EQ(s.achieved_in_obs, 0);
  EXPECT_TRUE(s.can_flip);
  EXPECT_FALSE(s.sparse_reward);
  EXPECT_EQ(s.obs_scale.size(), 50u);
  EXPECT_EQ(s.obs_offset.size(), 50u);
  EXPECT_EQ(s.protocol.rfind("antgather:", 0), 0u) << s.protocol;
  EXPECT_FALSE(env->mjcf().empty());
  GoalObs o = env->reset(4, ResetMode::kTrain);
  EXPECT_EQ(o.observation.size(), 50u);
  EXPECT_EQ(o.achieved_goal, Vec(o.observation.begin(), o.observation.begin() + 2));
  EXPECT_EQ(o.desired_goal, (Vec{0.0, 0.0}));
  EXPECT_EQ(o.observation.back(), 0.0);
  StepResult r = env->step(zero_action());
  EXPECT_EQ(r.obs.observation.size(), 50u);
  EXPECT_DOUBLE_EQ(r.obs.observation.back(), 0.01);
  for (int i = kAnt; i < kAnt + 20; ++i) {
    EXPECT_GE(r.obs.observation[static_cast<size_t>(i)], 0.0);
    EXPECT_LT(r.obs.observation[static_cast<size_t>(i)], 1.0);
  }
  double out[2] = {5, 5};
  const double ach[4] = {1, 2, 3, 4}, des[4] = {0, 0, 0, 0};
  env->compute_reward(ach, des, 2, out);
  EXPECT_EQ(out[0], 0.0);
  EXPECT_EQ(out[1], 0.0);
  auto* mj = dynamic_cast<MujocoEnv*>(env.get());
  ASSERT_NE(mj, nullptr);
  EXPECT_TRUE(mj->desired_goal().empty());
  EXPECT_DOUBLE_EQ(mj->dt(), 0.1);
}

}  // namespace
}  // namespace dgrl
