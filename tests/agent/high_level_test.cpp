// The high-level registry (kinds, names, parsing) and the HighLevel lifecycle: a learned high
// level trains on its own cadence behind update(), an evaluation's does not, and the others
// have nothing to update.
#include "agent/high_level.h"

#include <gtest/gtest.h>

#include <string>

#include "agent/evaluator.h"
#include "core/error.h"
#include "fixtures.h"
#include "learning/threads.h"

namespace dgrl {
namespace {

TEST(HighLevelRegistry, EveryNameParsesToItsKindAndBack) {
  for (const auto& [kind, name] : high_level_kinds()) {
    EXPECT_EQ(parse_high_level(name), kind);
    EXPECT_EQ(std::string(high_level_name(kind)), name);
  }
  EXPECT_EQ(parse_high_level("graph"), HighLevelKind::kGraph);
  EXPECT_EQ(parse_high_level("learned"), HighLevelKind::kLearned);
  EXPECT_EQ(parse_high_level("none"), HighLevelKind::kNone);
}

TEST(HighLevelRegistry, AnUnknownNameIsAOneLineErrorListingTheValidOnes) {
  try {
    parse_high_level("ris");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m, "high_level: unknown value 'ris' (expected one of {graph, learned, none})");
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

// one observation of the env's sizes, at the origin, with the goal at (1, 1, ...)
GoalObs origin(const EnvSpec& spec) {
  GoalObs o;
  o.observation.assign(spec.obs_dim, 0.0);
  o.achieved_goal.assign(spec.goal_dim, 0.0);
  o.desired_goal.assign(spec.goal_dim, 1.0);
  return o;
}

TEST(HighLevel, RegistryBuildsEachKindAndOnlyTheLearnedOneUpdates) {
  pin_compute_threads();
  RunConfig c = tiny_learned_config();
  Trainer t(c, fresh_dir("high_level_kinds", "dgrl_hl_test_"));
  EXPECT_EQ(t.high_level_kind(), HighLevelKind::kLearned);
  const GoalObs obs = origin(t.env().spec());
  Rng rng(3);
  for (const auto& [kind, name] : high_level_kinds()) {
    auto hl = t.make_controller(name);
    ASSERT_EQ(hl->kind(), kind);
    EXPECT_EQ(hl->name(), name);
    hl->reset(obs);
    const Subgoal s = hl->subgoal(obs);
    EXPECT_EQ(static_cast<int>(s.goal.size()), t.env().spec().goal_dim);
    if (kind == HighLevelKind::kNone) {
      EXPECT_EQ(s.goal, obs.desired_goal);
    }
    // built for evaluation (no exploration stream): nothing learns, whatever the point
    EXPECT_FALSE(hl->learns());
    UpdateTick tick;
    tick.step = c.hrac.k;
    const HighLevelUpdate u = hl->update(tick, rng);
    EXPECT_EQ(u.updates, 0);
    EXPECT_FALSE(u.adjacency);
    EXPECT_TRUE(u.nonfinite.empty());
  }
}

TEST(HighLevel, LearnedHighLevelTrainsEveryKStepsAndPerProposalAtAnEpisodesEnd) {
  pin_compute_threads();
  RunConfig c = tiny_learned_config();
  c.hrac.updates_per_proposal = 2;
  Trainer t(c, fresh_dir("high_level_cadence", "dgrl_hl_test_"));
  const EnvSpec& spec = t.env().spec();
  HRACManager manager(spec, c.hrac, c.seed);
  Rng explore(1), rng(2);
  auto hl = make_high_level(HighLevelKind::kLearned, t.graph(), t.agent(), c.planner, nullptr,
                            &manager, &explore);
  EXPECT_TRUE(hl->learns());
  GoalObs obs = origin(spec);
  hl->reset(obs);
  const Vec action(spec.act_dim, 0.0);
  for (int i = 0; i < 2 * c.hrac.k; ++i) {
    hl->subgoal(obs);
    hl->observe({action, 0.0, obs, false, i + 1 == 2 * c.hrac.k});
  }
  UpdateTick tick;
  tick.point = UpdateTick::kStep;
  for (long long step = 1; step <= 2 * c.hrac.k; ++step) {
    tick.step = step;
    EXPECT_EQ(hl->update(tick, rng).updates, step % c.hrac.k == 0 ? 2 : 0) << step;
  }
  tick.point = UpdateTick::kEpisodeEnd;
  tick.episode_steps = 2 * c.hrac.k + 1;  // three proposals' worth
  EXPECT_EQ(hl->update(tick, rng).updates, 6);
  // the hl/ columns' names, as the logger records them
  const auto m = hl->metrics();
  ASSERT_EQ(m.size(), 5u);
  EXPECT_EQ(m[0].first, "hl/critic_loss");
  EXPECT_EQ(m[4].first, "hl/adjacency_loss");
}

}  // namespace
}  // namespace dgrl
