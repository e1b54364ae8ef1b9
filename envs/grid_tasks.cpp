#include "envs/grid_tasks.h"

#include "core/error.h"
#include "envs/key_chest.h"
#include "envs/key_corridor.h"
#include "envs/visual_maze.h"

namespace dgrl {
namespace {

std::string listed(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

}  // namespace

const std::vector<std::string>& grid_task_names() {
  static const std::vector<std::string> names = {"keychest",      "minigrid-keycorridor-s4r3",
                                                 "visual-spiral", "visual-loop",
                                                 "visual-4goal",  "visual-8goal"};
  return names;
}

std::vector<std::string> grid_task_protocols(const std::string& name) {
  // hrac: the random start HRAC's agent.py trains and evaluates with; fixed-start: the S cell
  if (name == "keychest") return {"hrac", "fixed-start"};
  return {};
}

std::unique_ptr<GoalEnv> make_grid_task(const std::string& name, const EnvOptions& options) {
  if (!options.maze_file.empty())
    throw Error(name + ": has its layout built in and takes no maze file (leave it empty)");
  const auto protocols = grid_task_protocols(name);
  if (protocols.empty() && !options.protocol.empty())
    throw Error(name + ": has a single protocol, got protocol '" + options.protocol +
                "' (leave it empty)");
  if (!protocols.empty() && !options.protocol.empty()) {
    bool known = false;
    for (const auto& p : protocols) known = known || p == options.protocol;
    if (!known)
      throw Error(name + ": unknown protocol '" + options.protocol +
                  "' (valid: " + listed(protocols) + ")");
  }
  if (name == "keychest") {
    KeyChestSettings s;
    s.random_start = options.protocol != "fixed-start";
    return std::make_unique<KeyChestEnv>(s);
  }
  if (name == "minigrid-keycorridor-s4r3") return std::make_unique<KeyCorridorEnv>();
  if (name.rfind("visual-", 0) == 0)
    return std::make_unique<VisualMazeEnv>(VisualMazeEnv::layout(name));
  throw Error("grid task '" + name + "' is not known (valid: " + listed(grid_task_names()) + ")");
}

}  // namespace dgrl
