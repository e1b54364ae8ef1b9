#pragma once
// Helpers shared by the MuJoCo envs: MJCF text formatting and loading a generated MJCF string.
// Every env loads through load_mjcf() so that one mutex serialises MuJoCo's global XML parser
// state across all env types (two mutexes, one per env file, would still race).
#include <string>

#include "core/xml.h"  // xml_escape: MJCF attribute values come from free-text maze names

struct mjModel_;

namespace dgrl {

// Shortest text that reads back as the same double, so that MJCF geometry matches the MazeSpec
// geometry that the planner and point_free() use.
std::string mj_num(double v);
// Parses an MJCF document held in memory (through a MuJoCo VFS). Throws dgrl::Error starting
// with `who` and MuJoCo's message if the model is rejected. The caller owns the model
// (mj_deleteModel).
mjModel_* load_mjcf(const std::string& xml, const std::string& who);

}  // namespace dgrl
