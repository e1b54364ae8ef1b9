// UpdateSchedule: when the learners update (after each step, or HRAC's at each episode's end).
#include "agent/update_schedule.h"

#include <gtest/gtest.h>

#include "fixtures.h"
#include "learning/threads.h"

namespace dgrl {
namespace {

// HRAC's train.py trains the controller at the end of each episode, once per step of it.
TEST(UpdateSchedule, EpisodeScheduleUpdatesOncePerStepAtEachEpisodesEnd) {
  pin_compute_threads();
  RunConfig c = tiny_config();
  c.train.eval_episodes = 1;
  c.train.final_eval_episodes = 1;
  c.high_level = HighLevelKind::kNone;
  c.train.total_steps = 600;
  c.train.warmup_steps = 0;
  c.train.updates_per_step = 1;
  c.train.update_schedule = UpdateScheduleKind::kEpisode;
  c.train.eval_interval = 600;
  c.train.checkpoint_interval = 600;
  std::string d = fresh_dir("episode_schedule", "dgrl_eval_test_");
  Trainer t(c, d);
  t.run();
  EXPECT_EQ(t.agent().updates(), 600);
}

// An on-policy learner (HRAC's discrete A2C) updates once per episode, on that episode.
TEST(UpdateSchedule, AnOnPolicyLearnerUpdatesOncePerEpisode) {
  pin_compute_threads();
  RunConfig c = tiny_config();
  c.env = "keychest";
  c.low.algo = LowLevelAlgo::kA2C;
  c.low.bottleneck = false;
  c.high_level = HighLevelKind::kNone;
  c.train.random_eps = 0;
  c.train.eval_episodes = 1;
  c.train.final_eval_episodes = 1;
  c.train.total_steps = 1200;
  c.train.warmup_steps = 0;
  c.train.update_schedule = UpdateScheduleKind::kEpisode;
  c.train.eval_interval = 1200;
  c.train.checkpoint_interval = 1200;
  std::string d = fresh_dir("on_policy_schedule", "dgrl_eval_test_");
  Trainer t(c, d);
  const RunSummary s = t.run();
  EXPECT_EQ(s.steps, 1200);
  EXPECT_GE(t.agent().updates(), 1200 / 500);  // KeyChest's episodes last at most 500 steps
  EXPECT_LE(t.agent().updates(), 1200);
  // one update per finished training episode (metrics.csv counts them; the last may be cut
  // short by total_steps without an update)
  const double episodes = last_metrics(d).at("episodes");
  EXPECT_GE(t.agent().updates(), episodes - 1);
  EXPECT_LE(t.agent().updates(), episodes);
}

}  // namespace
}  // namespace dgrl
