// Seeded learning threshold (slow, labelled `slow`; run with scripts/test.sh --all): DGRL with the
// goal-graph planner reaches PointMaze-U's far goal within 40k environment steps.
#include <gtest/gtest.h>

#include <filesystem>

#include "agent/trainer.h"
#include "learning/threads.h"

namespace dgrl {
namespace {

TEST(Learning, GraphPlannerSolvesPointMazeU) {
  pin_compute_threads();
  std::string dir = (std::filesystem::temp_directory_path() / "dgrl_slow_pointmaze_u").string();
  std::filesystem::remove_all(dir);
  RunConfig cfg = load_config(std::string(DGRL_SOURCE_DIR) + "/configs/pointmaze_u.yaml",
                              {"total_steps=40000", "seed=0"});
  RunSummary s = Trainer(cfg, dir).run();
  EXPECT_GE(s.final_eval.success_rate, 0.8)
      << "final 50-episode success " << s.final_eval.success_rate;
}

}  // namespace
}  // namespace dgrl
