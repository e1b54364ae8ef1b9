#pragma once
// The task registry: explicit code, not static-init self-registration.
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"

namespace dgrl {

struct EnvOptions {
  std::string maze_file;  // override the task's maze file (empty: configs/mazes/<task>.yaml)
  // Named protocol of the task where the literature uses several (e.g. antmaze: "hrac" with
  // success within 5, "dhrl" within 0.5); empty = the task's default (the first of
  // env_protocols). EnvSpec::protocol always names the one in use.
  std::string protocol;
};

// Builds a registered task; throws dgrl::Error listing the valid names for an unknown one.
std::unique_ptr<GoalEnv> make_env(const std::string& name, const EnvOptions& options = {});
std::vector<std::string> env_names();
// A task's named protocols, its default first; empty for a task with a single unnamed protocol
// (the point mazes) or an unknown name.
std::vector<std::string> env_protocols(const std::string& name);
// Directory holding the maze files (DGRL_MAZE_DIR env var, else the source tree's configs/mazes).
std::string maze_dir();

}  // namespace dgrl
