#pragma once
// The task registry: explicit code, not static-init self-registration.
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"

namespace dgrl {

struct EnvOptions {
  std::string maze_file;  // override the task's maze file (empty: configs/mazes/<task>.yaml)
};

// Builds a registered task; throws dgrl::Error listing the valid names for an unknown one.
std::unique_ptr<GoalEnv> make_env(const std::string& name, const EnvOptions& options = {});
std::vector<std::string> env_names();
// Directory holding the maze files (DGRL_MAZE_DIR env var, else the source tree's configs/mazes).
std::string maze_dir();

}  // namespace dgrl
