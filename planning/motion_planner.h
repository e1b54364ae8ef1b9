#pragma once
// Motion planning in the plane with OMPL (RealVectorStateSpace(2) over the geometry's bounds),
// validity from a Geometry: states by free(), motions by the exact capsule sweep motion_free()
// (OMPL 1.5.2's default discrete validator lets simplified paths cut wall corners).
//
// Only an exact solution is a solution. OMPL's approximate solutions (the closest the tree got)
// are reported as kApproximate with no path, a search that used its whole time limit as
// kTimeout, and a start or goal in collision or out of bounds as kInvalidStart / kInvalidGoal
// before any planning (so an impossible query costs no time).
//
// Randomness: OMPL seeds every sampler from one process-wide seed (ompl::RNG::setSeed), which
// can be set once, before the first plan; set_motion_seed() does that. Within one process the
// same sequence of queries then gives the same paths.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "planning/geometry.h"

namespace dgrl {

struct MotionSettings {
  std::string planner = "rrtconnect";  // rrtconnect | rrtstar | prmstar
  double time_limit = 0.1;             // seconds per query (wall clock), > 0
  double goal_tolerance = 1e-6;        // world units: how close the path must end to the goal
  bool simplify = true;                // shortcut the path (keeps every segment motion-free)
  // rrtstar / prmstar: stop at the first exact path no longer than this (world units), so an
  // optimizing planner does not burn its whole time_limit once it is good enough; 0: refine
  // until time_limit
  double cost_threshold = 0;
};

enum class MotionStatus { kExact, kApproximate, kTimeout, kInvalidStart, kInvalidGoal };
// "exact", "approximate", "timeout", "invalid_start", "invalid_goal"
const char* to_string(MotionStatus s);

struct MotionPlan {
  MotionStatus status = MotionStatus::kTimeout;
  std::vector<std::array<double, 2>> path;  // start .. goal; empty unless kExact
  double length = 0;                        // Euclidean length of path
  double seconds = 0;                       // wall time of the query
  explicit operator bool() const { return status == MotionStatus::kExact; }
};

// Throws dgrl::Error for bad settings (unknown planner, time_limit <= 0, ...).
void validate(const MotionSettings& s, const std::string& source);
// Plans from start to goal. For rrtstar/prmstar, which refine until the time limit, the best
// exact path found by then is returned.
MotionPlan plan_motion(const Geometry& geometry, const std::array<double, 2>& start,
                       const std::array<double, 2>& goal, const MotionSettings& settings);
// Sets OMPL's process-wide seed; only the first call in a process has an effect (OMPL's rule).
// Returns false if OMPL had already seeded itself.
bool set_motion_seed(uint64_t seed);

// The geodesic oracle for evaluation: the shortest collision-free path length from start to
// goal, from a simplified RRT-Connect path refined by PRM* (stopped at a 5% shorter path or
// after time_limit). 0 when no exact path is found (the query is then unusable, never an
// approximate answer).
double geodesic_length(const Geometry& geometry, const std::array<double, 2>& start,
                       const std::array<double, 2>& goal, double time_limit = 0.1);

}  // namespace dgrl
