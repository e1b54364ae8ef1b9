#pragma once
// The discrete grid tasks of the registry (envs/registry.cpp): HRAC's KeyChest, MiniGrid's
// KeyCorridorS4R3 and the seed's visual mazes. Kept here, as envs/ant_tasks.h keeps the Ant
// tasks, so that the registry only forwards to them.
#include <memory>
#include <string>
#include <vector>

#include "core/goal_env.h"
#include "envs/registry.h"

namespace dgrl {

const std::vector<std::string>& grid_task_names();
// A grid task's named protocols, its default first; empty for one with a single protocol.
std::vector<std::string> grid_task_protocols(const std::string& name);
// Throws dgrl::Error for an unknown protocol, or for a maze file (grid tasks have none).
std::unique_ptr<GoalEnv> make_grid_task(const std::string& name, const EnvOptions& options);

}  // namespace dgrl
