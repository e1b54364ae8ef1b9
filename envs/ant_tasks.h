#pragma once
// The Ant task table: for each registered Ant task, the extra bodies its maze file cannot express
// (movable blocks, raised floor, chasm) and its named protocols, with the literature's numbers.
// Numbers come from ../shared/reference/anchors.md (HRAC §2.2, RIS §3.2, DHRL §4.4, OGBench §5)
// unless a comment in ant_tasks.cpp says otherwise.
#include <string>
#include <vector>

#include "core/maze_spec.h"
#include "envs/ant_maze.h"

namespace dgrl {

struct AntTaskSetup {
  AntMazeExtras extras;
  AntMazeProtocol protocol;
};

// The Ant tasks, in registry order.
const std::vector<std::string>& ant_task_names();
// A task's named protocols, its default first; empty for a name that is not an Ant task.
std::vector<std::string> ant_protocols(const std::string& task);
// The extras and protocol of `task` under `protocol` ("" = the default) for its loaded maze
// (cell-based tasks take their points from the maze's cell centres; AntMazeEnv validates them).
// Throws dgrl::Error for an unknown task or protocol, listing the valid ones, or if the maze
// lacks a cell the protocol needs.
AntTaskSetup ant_task_setup(const std::string& task, const std::string& protocol,
                            const MazeSpec& maze);

}  // namespace dgrl
