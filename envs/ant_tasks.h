#pragma once
// The Ant task table: for each registered Ant task, the extra bodies its maze file cannot express
// (movable blocks, raised floor, chasm) and its named protocols, with the literature's numbers.
// Numbers come from the papers' official code (HRAC: trzhang0116/HRAC envs/create_maze_env.py
// and envs/maze_env.py; RIS: elliotchanesane31/RIS multiworld ant_maze.py; DHRL:
// jayLEE0301/dhrl_official envs/antenv; OGBench: seohongpark/ogbench) unless a comment in
// ant_tasks.cpp says otherwise.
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
