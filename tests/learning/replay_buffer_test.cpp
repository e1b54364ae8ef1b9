// ReplayBuffer: HER relabelling strategies, rewards of relabelled goals, ring overwrite, and an
// exact serialize round trip.
#include "learning/replay_buffer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"

namespace dgrl {
namespace {

std::string error_of_add(ReplayBuffer& rb, const EpisodeRecord& ep) {
  try {
    rb.add(ep);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

// 1-D walk: obs = [x], achieved = [x, 0], x = t; the episode's goal is far away.
EnvSpec walk_spec(int T) {
  EnvSpec s;
  s.name = "walk";
  s.obs_dim = 1;
  s.goal_dim = 2;
  s.act_dim = 1;
  s.obs_scale = {1.0};
  s.obs_offset = {0.0};
  s.goal_low = {-100, -100};
  s.goal_high = {100, 100};
  s.max_episode_steps = T;
  s.success_threshold = 0.5;
  s.sparse_reward = true;
  return s;
}

EpisodeRecord walk(int T, double offset = 0) {
  EpisodeRecord ep;
  ep.steps = T;
  for (int t = 0; t <= T; ++t) {
    ep.obs.push_back(offset + t);
    ep.achieved.push_back(offset + t);
    ep.achieved.push_back(0);
  }
  for (int t = 0; t < T; ++t) ep.actions.push_back(0.5);
  ep.desired = {1000, 1000};
  return ep;
}

// Two buffers give the same batches for the same stream.
void expect_same_samples(const ReplayBuffer& a, const ReplayBuffer& b, int n, uint64_t seed) {
  Rng ra(seed), rb(seed);
  Batch x, y;
  a.sample(n, ra, &x);
  b.sample(n, rb, &y);
  EXPECT_EQ(x.obs, y.obs);
  EXPECT_EQ(x.goal, y.goal);
  EXPECT_EQ(x.reward, y.reward);
}

ReplaySettings her(const std::string& strategy, double ratio) {
  ReplaySettings r;
  r.capacity = 10000;
  r.her_strategy = parse_her_strategy(strategy);
  r.her_ratio = ratio;
  return r;
}

TEST(ReplayBuffer, FutureGoalsComeFromLaterStepsOfTheSameEpisode) {
  ReplayBuffer rb(walk_spec(20), her("future", 1.0));
  rb.add(walk(20));
  Rng rng(1);
  Batch b;
  rb.sample(2000, rng, &b);
  for (int i = 0; i < b.n; ++i) {
    double x = b.obs[i], gx = b.goal[2 * i];
    EXPECT_GT(gx, x);     // strictly later than t
    EXPECT_LE(gx, 20.0);  // within the episode
    EXPECT_EQ(b.next_obs[i], x + 1);
    // reward follows the spec for the relabelled goal and the next achieved goal
    double expect = std::abs((x + 1) - gx) <= 0.5 ? 0.0 : -1.0;
    EXPECT_EQ(b.reward[i], expect);
  }
}

// her_future_steps bounds how far ahead the relabelled goal lies, and every offset within the
// bound is drawn; near the episode's end the bound is the end.
TEST(ReplayBuffer, FutureGoalsStayWithinHerFutureSteps) {
  ReplaySettings s = her("future", 1.0);
  s.her_future_steps = 3;
  ReplayBuffer rb(walk_spec(20), s);
  rb.add(walk(20));
  Rng rng(1);
  Batch b;
  rb.sample(4000, rng, &b);
  std::vector<int> seen(4, 0);
  int t18_to19 = 0, t18_to20 = 0;  // near the end: uniform over the steps left, not clamped
  for (int i = 0; i < b.n; ++i) {
    const double x = b.obs[i], gx = b.goal[2 * i];
    EXPECT_GT(gx, x);
    EXPECT_LE(gx, std::min(x + 3, 20.0));
    if (gx > x && gx <= x + 3) ++seen.at(static_cast<int>(gx - x));
    if (x == 18) (gx == 19 ? t18_to19 : t18_to20) += 1;
  }
  for (int k = 1; k <= 3; ++k) EXPECT_GT(seen[k], 0) << "offset " << k;
  // t = 18 has 2 steps left: each about half the time (clamping offsets 1-3 to the end would
  // give step 20 two thirds)
  ASSERT_GT(t18_to19 + t18_to20, 100);
  EXPECT_NEAR(static_cast<double>(t18_to20) / (t18_to19 + t18_to20), 0.5, 0.12);
}

// goal_source=subgoal: a transition that is not relabelled keeps the subgoal of its own step (the
// goal HRAC's controller chased), rewarded against it; serialize keeps every step's subgoal.
TEST(ReplayBuffer, SubgoalSourceKeepsEachStepsSubgoal) {
  ReplaySettings r = her("none", 0.0);
  r.goal_source = GoalSource::kSubgoal;
  ReplayBuffer rb(walk_spec(20), r);
  EpisodeRecord ep = walk(20);
  for (int t = 0; t < 20; ++t) {  // subgoal of step t: x = t + 1 on even steps, far on odd ones
    ep.step_goals.push_back(t % 2 == 0 ? t + 1 : 500);
    ep.step_goals.push_back(0);
  }
  rb.add(ep);
  Rng rng(3);
  Batch b;
  rb.sample(1000, rng, &b);
  for (int i = 0; i < b.n; ++i) {
    const int t = static_cast<int>(b.obs[i]);
    EXPECT_EQ(b.goal[2 * i], t % 2 == 0 ? t + 1 : 500) << "step " << t;
    EXPECT_EQ(b.reward[i], t % 2 == 0 ? 0.0f : -1.0f);
  }
  ReplayBuffer copy(walk_spec(20), r);
  copy.deserialize(rb.serialize(), "test");
  expect_same_samples(rb, copy, 200, 4);
  // a buffer that keeps one goal per episode cannot read it
  ReplayBuffer per_episode(walk_spec(20), her("none", 0.0));
  EXPECT_THROW(per_episode.deserialize(rb.serialize(), "test"), Error);
  // an episode without its subgoals is refused
  EXPECT_THROW(rb.add(walk(20)), Error);
}

// An on-policy learner's batch: the newest episode in order, each step with its own subgoal and
// the reward against it, nothing relabelled even when the buffer relabels its samples.
TEST(ReplayBuffer, NewestEpisodeComesWholeAndInOrder) {
  ReplaySettings r = her("future", 0.8);
  r.goal_source = GoalSource::kSubgoal;
  ReplayBuffer rb(walk_spec(20), r);
  Batch b;
  EXPECT_THROW(rb.newest_episode(&b), Error);  // nothing stored yet
  for (int e = 0; e < 3; ++e) {
    EpisodeRecord ep = walk(12 + e, 100.0 * e);
    for (int t = 0; t < 12 + e; ++t) {
      ep.step_goals.push_back(t % 2 == 0 ? 100.0 * e + t + 1 : 500);
      ep.step_goals.push_back(0);
    }
    rb.add(ep);
    rb.newest_episode(&b);
    ASSERT_EQ(b.n, 12 + e);
    for (int t = 0; t < b.n; ++t) {
      EXPECT_EQ(b.obs[t], 100.0f * e + t) << "episode " << e << " step " << t;
      EXPECT_EQ(b.next_obs[t], 100.0f * e + t + 1);
      EXPECT_EQ(b.goal[2 * t], t % 2 == 0 ? 100.0f * e + t + 1 : 500.0f);
      EXPECT_EQ(b.reward[t], t % 2 == 0 ? 0.0f : -1.0f);
    }
  }
}

TEST(ReplayBuffer, FinalAndEpisodeStrategies) {
  Rng rng(2);
  Batch b;
  ReplayBuffer fin(walk_spec(10), her("final", 1.0));
  fin.add(walk(10));
  fin.sample(500, rng, &b);
  for (int i = 0; i < b.n; ++i) EXPECT_EQ(b.goal[2 * i], 10.0);
  ReplayBuffer epi(walk_spec(10), her("episode", 1.0));
  epi.add(walk(10));
  epi.sample(2000, rng, &b);
  bool saw_past = false;
  for (int i = 0; i < b.n; ++i) {
    EXPECT_GE(b.goal[2 * i], 0.0);
    EXPECT_LE(b.goal[2 * i], 10.0);
    saw_past = saw_past || b.goal[2 * i] < b.obs[i];
  }
  EXPECT_TRUE(saw_past);
}

TEST(ReplayBuffer, NoRelabellingKeepsTheEpisodeGoal) {
  ReplayBuffer rb(walk_spec(10), her("future", 0.0));
  rb.add(walk(10));
  Rng rng(3);
  Batch b;
  rb.sample(300, rng, &b);
  for (int i = 0; i < b.n; ++i) {
    EXPECT_EQ(b.goal[2 * i], 1000.0);
    EXPECT_EQ(b.reward[i], -1.0);
  }
}

TEST(ReplayBuffer, RelabelRatioIsRespected) {
  ReplayBuffer rb(walk_spec(10), her("future", 0.8));
  rb.add(walk(10));
  Rng rng(4);
  Batch b;
  rb.sample(20000, rng, &b);
  int relabelled = 0;
  for (int i = 0; i < b.n; ++i) relabelled += b.goal[2 * i] != 1000.0f;
  EXPECT_NEAR(relabelled / 20000.0, 0.8, 0.02);
}

// RIS's HER.py split: 40% future goals of the same episode, 40% achieved goals after random
// transitions anywhere in the buffer, 20% the rollout's own goal.
TEST(ReplayBuffer, RisSplitDrawsRandomBufferGoalsFromEveryEpisode) {
  ReplaySettings r = her("future", 0.4);
  r.her_random_ratio = 0.4;
  ReplayBuffer rb(walk_spec(10), r);
  rb.add(walk(10));         // achieved x in 0..10
  rb.add(walk(10, 100.0));  // achieved x in 100..110
  Rng rng(4);
  Batch b;
  const int n = 40000;
  rb.sample(n, rng, &b);
  int own = 0, other_episode = 0, earlier_or_same = 0;
  for (int i = 0; i < b.n; ++i) {
    const float gx = b.goal[2 * i], ox = b.obs[i];
    if (gx == 1000.0f) {
      ++own;
      continue;
    }
    // a future goal comes after the transition in its own episode; only random buffer goals
    // land in the other episode or at or before the transition's own step
    const bool same_episode = (gx >= 100) == (ox >= 100);
    if (!same_episode) ++other_episode;
    if (same_episode && gx <= ox) ++earlier_or_same;
    EXPECT_NE(gx, ox < 100 ? 0.0f : 100.0f);  // never an episode's first state (achieved after)
  }
  EXPECT_NEAR(own / static_cast<double>(n), 0.2, 0.015);
  // half of the random draws fall in the other episode (two episodes of equal length)
  EXPECT_NEAR(other_episode / static_cast<double>(n), 0.2, 0.015);
  EXPECT_GT(earlier_or_same, 0);
}

// A goal the env holds out of training is never a batch's goal nor a subgoal candidate: HER and
// buffer draws that land in the box fall back to the episode's own goal.
TEST(ReplayBuffer, HeldOutGoalsAreNeverTrainedOn) {
  EnvSpec spec = walk_spec(20);
  spec.held_out_goals = {GoalBox{{5, -1}, {9, 1}}};  // x in [5, 9] of the walk
  ReplaySettings r = her("future", 0.4);
  r.her_random_ratio = 0.4;
  ReplayBuffer rb(spec, r);
  rb.add(walk(20));
  Rng rng(6);
  Batch b;
  const int n = 20000;
  rb.sample(n, rng, &b);
  rb.sample_candidates(rng, &b);
  int own = 0;
  for (int i = 0; i < n; ++i) {
    const float gx = b.goal[2 * i];
    EXPECT_FALSE(gx >= 5 && gx <= 9) << gx;
    own += gx == 1000.0f;
    const float cx = b.cand_goal[2 * i];
    EXPECT_FALSE(cx >= 5 && cx <= 9) << cx;
  }
  // 0.2 kept their own goal, and the relabels that fell in the box joined them
  EXPECT_GT(own / static_cast<double>(n), 0.3);
  // without the box the same draws do land there
  ReplayBuffer open(walk_spec(20), r);
  open.add(walk(20));
  Rng rng2(6);
  open.sample(n, rng2, &b);
  EXPECT_TRUE(std::any_of(b.goal.begin(), b.goal.end(), [](float g) { return g >= 5 && g <= 9; }));
  // a manager's subgoals could lie anywhere, so per-step goals are refused
  r.goal_source = GoalSource::kSubgoal;
  try {
    ReplayBuffer bad(spec, r);
    ADD_FAILURE() << "accepted replay.goal_source subgoal with held-out goals";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("replay.goal_source episode"), std::string::npos);
  }
}

TEST(ReplayBuffer, ShortEpisodesAreSampledUniformlyOverTransitions) {
  ReplayBuffer rb(walk_spec(20), her("none", 0.0));
  rb.add(walk(2, 0));     // 2 transitions, obs 0..1
  rb.add(walk(18, 100));  // 18 transitions, obs 100..117
  Rng rng(5);
  Batch b;
  rb.sample(20000, rng, &b);
  int first = 0;
  for (int i = 0; i < b.n; ++i) first += b.obs[i] < 50;
  EXPECT_NEAR(first / 20000.0, 0.1, 0.01);
}

TEST(ReplayBuffer, RingDropsTheOldestEpisode) {
  ReplaySettings r = her("none", 0.0);
  r.capacity = 20;  // two slots of 10 steps
  ReplayBuffer rb(walk_spec(10), r);
  rb.add(walk(10, 0));
  rb.add(walk(10, 100));
  rb.add(walk(10, 200));
  EXPECT_EQ(rb.num_episodes(), 2);
  EXPECT_EQ(rb.transitions(), 20);
  Rng rng(6);
  Batch b;
  rb.sample(1000, rng, &b);
  for (int i = 0; i < b.n; ++i) EXPECT_GE(b.obs[i], 100.0);
}

TEST(ReplayBuffer, SerializeRoundTripIsExact) {
  ReplayBuffer a(walk_spec(10), her("future", 0.8));
  a.add(walk(10, 0));
  a.add(walk(7, 50));
  ReplayBuffer b(walk_spec(10), her("future", 0.8));
  b.deserialize(a.serialize(), "test");
  expect_same_samples(a, b, 256, 7);
  EXPECT_EQ(a.transitions(), b.transitions());
}

TEST(ReplayBuffer, ByteObservationsComeBackExactlyAndRoundTrip) {
  // obs_bytes: the walk's positions as pixel values t / 255, kept as bytes
  EnvSpec s = walk_spec(10);
  s.obs_bytes = true;
  EpisodeRecord ep = walk(10);
  for (double& o : ep.obs) o /= 255.0;
  ReplayBuffer a(s, her("future", 0.8));
  a.add(ep);
  Batch b;
  Rng rng(3);
  a.sample(64, rng, &b);
  for (int i = 0; i < b.n; ++i) {
    const double t = b.obs[i] * 255.0;
    EXPECT_NEAR(t, std::round(t), 1e-4);
    EXPECT_EQ(b.next_obs[i], static_cast<float>((std::round(t) + 1) / 255.0));
  }
  std::vector<float> row(1);
  a.copy_obs(0, 4, row.data());
  EXPECT_EQ(row[0], static_cast<float>(4 / 255.0));
  ReplayBuffer c(s, her("future", 0.8));
  c.deserialize(a.serialize(), "test");
  expect_same_samples(a, c, 128, 5);
  // a value that is not a byte / 255 is the env's bug, named
  ep.obs[3] = 0.3;
  const std::string err = error_of_add(a, ep);
  EXPECT_NE(err.find("obs_bytes"), std::string::npos) << err;
}

TEST(ReplayBuffer, GoalObservationsShowEachRowsGoal) {
  // byte observations t / 255 of the walk; a goal's observation is its x / 255, so every row's
  // goal_obs must equal its goal's x / 255 whether the goal is relabelled (the stored row where
  // it was achieved), a random buffer state's, or the episode's own (asked of the env once)
  EnvSpec s = walk_spec(10);
  s.obs_bytes = true;
  int asked = 0;
  s.goal_observation = [&asked](const double* g, double* out) {
    ++asked;
    out[0] = std::fmod(g[0], 256.0) / 255.0;
  };
  ReplaySettings r = her("future", 0.4);
  r.her_random_ratio = 0.4;
  ReplayBuffer a(s, r);
  a.keep_goal_observations();
  for (int e = 0; e < 3; ++e) {
    EpisodeRecord ep = walk(10, 20.0 * e);
    for (double& o : ep.obs) o /= 255.0;
    ep.desired = {200.0 + e, 0};
    a.add(ep);
  }
  EXPECT_EQ(asked, 3) << "one goal observation per added episode";
  Batch b;
  Rng rng(4);
  a.sample(256, rng, &b);
  ASSERT_EQ(b.goal_obs.size(), 256u);
  int own = 0;
  for (int i = 0; i < b.n; ++i) {
    EXPECT_EQ(b.goal_obs[i], static_cast<float>(std::fmod(b.goal[2 * i], 256.0) / 255.0)) << i;
    own += b.goal[2 * i] >= 200;
  }
  EXPECT_GT(own, 20) << "some rows keep the episode's goal";
  ReplayBuffer c(s, r);
  c.keep_goal_observations();
  c.deserialize(a.serialize(), "test");
  Rng r1(7), r2(7);
  Batch x, y;
  a.sample(64, r1, &x);
  c.sample(64, r2, &y);
  EXPECT_EQ(x.goal_obs, y.goal_obs);
  // refused: an env without goal observations, a goal per step, after episodes were added
  ReplayBuffer plain(walk_spec(10), her("future", 0.8));
  EXPECT_THROW(plain.keep_goal_observations(), Error);
  ReplaySettings per_step = her("future", 0.8);
  per_step.goal_source = GoalSource::kSubgoal;
  ReplayBuffer sub(s, per_step);
  EXPECT_THROW(sub.keep_goal_observations(), Error);
  EXPECT_THROW(a.keep_goal_observations(), Error);
}

TEST(ReplayBuffer, RejectsTruncatedOrForeignImages) {
  ReplayBuffer a(walk_spec(10), her("future", 0.8));
  a.add(walk(10));
  std::string img = a.serialize();
  ReplayBuffer b(walk_spec(10), her("future", 0.8));
  EXPECT_THROW(b.deserialize(img.substr(0, img.size() / 2), "x"), Error);
  ReplayBuffer c(walk_spec(12), her("future", 0.8));
  EXPECT_THROW(c.deserialize(img, "x"), Error);
  EXPECT_THROW(parse_her_strategy("past"), Error);
}

}  // namespace
}  // namespace dgrl
