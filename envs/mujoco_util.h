#pragma once
// Helpers shared by the MuJoCo envs: MJCF text formatting and loading a generated MJCF string.
// Every env loads through load_mjcf() so that one mutex serialises MuJoCo's global XML parser
// state across all env types (two mutexes, one per env file, would still race).
#include <cstdint>
#include <string>

#include "core/rng.h"
#include "core/xml.h"  // xml_escape: MJCF attribute values come from free-text maze names

struct mjModel_;

namespace dgrl {

// Shortest text that reads back as the same double, so that MJCF geometry matches the MazeSpec
// geometry that the planner and point_free() use.
std::string mj_num(double v);
// The maze envs' random state for checkpoints: their stream plus the count of evaluation resets
// since the last seeded reset (which task of a multi-task protocol comes next), as
// "<engine state>|<count>". parse throws dgrl::Error starting with `who` on a malformed string
// and leaves rng and count unchanged.
std::string env_rng_state(const Rng& rng, uint64_t eval_episodes);
void parse_env_rng_state(const std::string& s, const std::string& who, Rng* rng,
                         uint64_t* eval_episodes);
// Parses an MJCF document held in memory (through a MuJoCo VFS). Throws dgrl::Error starting
// with `who` and MuJoCo's message if the model is rejected. The caller owns the model
// (mj_deleteModel).
mjModel_* load_mjcf(const std::string& xml, const std::string& who);

}  // namespace dgrl
