// GraphBuilder through tiny real runs: the geometry-checked planner (walls map and learned
// occupancy map, checkpointed and resumed exactly), SoRB critic edge costs, and the planner
// settings an evaluation may change.
#include "agent/graph_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/fs.h"
#include "fixtures.h"
#include "learning/threads.h"
#include "test_util.h"

namespace dgrl {
namespace {

TEST(Trainer, GeometryCheckedPlannerTrainsAndEvaluates) {
  pin_compute_threads();
  for (const char* geometry : {"map", "octomap"}) {
    std::string dir = fresh_dir(std::string("geometry_") + geometry);
    RunConfig c = tiny_config();
    c.planner.geometry = parse_enum(geometry_mode_names(), "planner.geometry", geometry);
    Trainer t(c, dir);
    RunSummary s = t.run();
    EXPECT_EQ(s.steps, 1200);
    ASSERT_NE(t.geometry(), nullptr) << geometry;
    EXPECT_EQ(t.geometry()->name(), geometry);
    // the eval start is free in the walls map; the learned map knows it once visited
    if (std::string(geometry) == "map") {
      EXPECT_TRUE(t.geometry()->free(0, 0));
    }
    EXPECT_FALSE(t.geometry()->free(0, 4)) << geometry;  // inside the wall in both
    EvalResult r = t.evaluate("graph", 2);
    EXPECT_EQ(r.episodes, 2);
    // an opened run checks with the same map it trained with
    auto opened = Trainer::open(dir);
    ASSERT_NE(opened->geometry(), nullptr) << geometry;
    for (double x = -2; x <= 10; x += 0.9)
      for (double y = -2; y <= 10; y += 0.9)
        EXPECT_EQ(opened->geometry()->motion_free(0, 0, x, y),
                  t.geometry()->motion_free(0, 0, x, y))
            << geometry << " " << x << "," << y;
  }
  // the learned map is checkpointed as it was at the last graph rebuild, so an interrupted
  // run resumes exactly (the replay has moved on since that rebuild)
  RunConfig c = tiny_config();
  c.planner.geometry = GeometryMode::kOctomap;
  std::string a = fresh_dir("octomap_straight"), b = fresh_dir("octomap_interrupted");
  { Trainer(c, a).run(); }
  { Trainer(c, b).run(/*stop_after_steps=*/700); }
  { Trainer::resume(b)->run(); }
  EXPECT_EQ(learning_rows(a), learning_rows(b));
}

TEST(Trainer, CriticEdgeCostsReplaceTheObservedSteps) {
  pin_compute_threads();
  std::string dir = fresh_dir("critic_costs");
  RunConfig c = tiny_config();
  c.graph.edge_cost = EdgeCost::kCritic;
  c.planner.prune_after = 1;
  Trainer t(c, dir);
  t.run();
  const GoalGraph& g = t.graph();
  ASSERT_GT(g.num_edges(), 0);
  int overridden = 0;
  for (const GraphEdge& e : g.edges()) {
    overridden += e.cost_overridden;
    EXPECT_TRUE(std::isfinite(e.cost));
    EXPECT_GT(e.cost, 0);
  }
  EXPECT_EQ(overridden, g.num_edges());
  EXPECT_EQ(t.evaluate("graph", 2).episodes, 2);
  // the final evaluation's episodes, one line each (this tiny graph finds no path yet)
  std::istringstream plans(read_file(dir + "/plans.jsonl"));
  std::string line;
  int lines = 0;
  while (std::getline(plans, line)) {
    auto ep = nlohmann::json::parse(line);
    EXPECT_EQ(ep["episode"], lines++);
    // the whole observation where it ended (the point maze's: x, y and their velocities)
    EXPECT_EQ(ep["end_observation"].size(), 4u);
  }
  EXPECT_EQ(lines, c.train.final_eval_episodes);
  // a plan is written as code tuples with their goal-space prototypes
  ASSERT_GE(g.num_nodes(), 2);
  std::vector<EpisodeTrace> traces(1);
  traces[0].plans = {{0, 1}};
  traces[0].start = {0, 0};
  traces[0].goal = {3, 4};
  traces[0].achieved = {{1, 0}, {3, 1}, {2, 2}};
  traces[0].end_observation = {2, 2, 0.5, -0.5};
  auto j = nlohmann::json::parse(t.plans_jsonl(traces));
  EXPECT_EQ(j["end_observation"].get<std::vector<double>>(), traces[0].end_observation);
  // where it ended and how close it came (sqrt 5 from the goal at the end, (2, 2))
  EXPECT_EQ(j["end"].get<std::vector<double>>(), (std::vector<double>{2, 2}));
  EXPECT_DOUBLE_EQ(j["closest_distance"].get<double>(), std::sqrt(5.0));
  EXPECT_EQ(j["steps"], 3);
  ASSERT_EQ(j["plans"].size(), 1u);
  for (int n : {0, 1}) {
    EXPECT_EQ(j["plans"][0][n]["node"], n);
    EXPECT_EQ(j["plans"][0][n]["code"].get<CodeTuple>(), g.node(n).code);
    EXPECT_EQ(j["plans"][0][n]["goal"].get<std::vector<double>>(), g.node(n).mean_goal);
  }
}

TEST(Trainer, EvaluationMayChangeOnlyThePlannerSettings) {
  pin_compute_threads();
  std::string dir = fresh_dir("planner_overrides");
  RunConfig c = tiny_config();  // trained without a geometry
  { Trainer(c, dir).run(); }
  auto t = Trainer::open(dir);
  ASSERT_EQ(t->geometry(), nullptr);
  t->override_planner({"planner.horizon=3", "planner.geometry=octomap"});
  EXPECT_EQ(t->config().planner.horizon, 3);
  // the occupancy map is learned from the checkpoint's replay
  ASSERT_NE(t->geometry(), nullptr);
  EXPECT_EQ(t->geometry()->name(), "octomap");
  EXPECT_FALSE(t->geometry()->free(0, 4));
  EvalResult checked = t->evaluate("graph", 2);
  EXPECT_EQ(checked.geometry, "octomap");
  // the evaluation says what the geometry did, not only what it was (this tiny graph finds no
  // path yet, so nothing is checked here; tests/planning/graph_planner_test.cpp counts real checks)
  const auto checked_json = nlohmann::json::parse(checked.to_json());
  EXPECT_EQ(checked_json.at("edge_checks").get<long long>(), checked.edge_checks);
  EXPECT_EQ(checked_json.at("motion_plans").get<long long>(), checked.motion_plans);
  EXPECT_EQ(checked_json.at("edges_blocked").get<long long>(), checked.edges_blocked);
  EXPECT_LE(checked.edges_blocked, checked.edge_checks);
  EXPECT_LE(checked.motion_plans, checked.edge_checks);
  t->override_planner({"planner.geometry=none"});
  EXPECT_EQ(t->geometry(), nullptr);
  // searches cut short by their budget are counted, so `dgrl eval` can say so
  EvalResult full = t->evaluate("graph", 2);
  EXPECT_GT(full.searches, 0);
  EXPECT_EQ(full.searches_limited, 0);
  EXPECT_EQ(full.edge_checks, 0);  // no geometry, nothing checked
  t->override_planner({"planner.max_expansions=1"});
  EvalResult cut = t->evaluate("graph", 2);
  EXPECT_GT(cut.searches_limited, 0);
  EXPECT_LE(cut.searches_limited, cut.searches);
  t->override_planner({"planner.max_expansions=0"});
  for (const std::string bad : {"low.actor_critic.gamma=0.5", "seed=3", "planner.horizon=ten",
                                "planner.no_such_key=1", "planner.horizon"}) {
    try {
      t->override_planner({bad});
      ADD_FAILURE() << bad << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("planner"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(t->config().planner.horizon, 3);  // a refused change leaves the settings as they were
}

}  // namespace
}  // namespace dgrl
