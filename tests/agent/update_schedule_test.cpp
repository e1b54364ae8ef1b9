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

}  // namespace
}  // namespace dgrl
