#include "planning/motion_planner.h"

#include <ompl/base/MotionValidator.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <chrono>
#include <cmath>

#include "core/error.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace dgrl {
namespace {

const double* xy(const ob::State* s) {
  return s->as<ob::RealVectorStateSpace::StateType>()->values;
}

// OMPL asks two questions of a motion: is all of it free, and if not, how far is it free.
class CapsuleValidator : public ob::MotionValidator {
 public:
  CapsuleValidator(const ob::SpaceInformationPtr& si, const Geometry& g)
      : ob::MotionValidator(si), g_(g) {}

  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    const double *a = xy(s1), *b = xy(s2);
    bool ok = g_.motion_free(a[0], a[1], b[0], b[1]);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }

  bool checkMotion(const ob::State* s1, const ob::State* s2,
                   std::pair<ob::State*, double>& last_valid) const override {
    if (checkMotion(s1, s2)) return true;
    // bisection on the fraction t whose prefix segment is still free (to 1e-3 of the length)
    const double *a = xy(s1), *b = xy(s2);
    double lo = 0, hi = 1;
    for (int i = 0; i < 10; ++i) {
      double t = 0.5 * (lo + hi);
      (g_.motion_free(a[0], a[1], a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])) ? lo : hi) =
          t;
    }
    if (last_valid.first) si_->getStateSpace()->interpolate(s1, s2, lo, last_valid.first);
    last_valid.second = lo;
    return false;
  }

 private:
  const Geometry& g_;
};

double path_length(const std::vector<std::array<double, 2>>& p) {
  double len = 0;
  for (size_t i = 1; i < p.size(); ++i)
    len += std::hypot(p[i][0] - p[i - 1][0], p[i][1] - p[i - 1][1]);
  return len;
}

}  // namespace

const char* to_string(MotionStatus s) {
  switch (s) {
    case MotionStatus::kExact:
      return "exact";
    case MotionStatus::kApproximate:
      return "approximate";
    case MotionStatus::kTimeout:
      return "timeout";
    case MotionStatus::kInvalidStart:
      return "invalid_start";
    case MotionStatus::kInvalidGoal:
      return "invalid_goal";
  }
  return "?";
}

void validate(const MotionSettings& s, const std::string& source) {
  if (s.planner != "rrtconnect" && s.planner != "rrtstar" && s.planner != "prmstar")
    throw Error(source + ": motion planner '" + s.planner +
                "' is unknown (valid: rrtconnect, rrtstar, prmstar)");
  if (!(s.time_limit > 0) || !std::isfinite(s.time_limit))
    throw Error(source + ": motion time_limit must be > 0 seconds");
  if (!(s.goal_tolerance > 0) || !std::isfinite(s.goal_tolerance))
    throw Error(source + ": motion goal_tolerance must be > 0");
  if (!(s.cost_threshold >= 0) || !std::isfinite(s.cost_threshold))
    throw Error(source + ": motion cost_threshold must be >= 0");
}

bool set_motion_seed(uint64_t seed) {
  static bool done = false;
  if (done) return false;
  done = true;
  ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(seed % 4294967291u + 1));
  return true;
}

MotionPlan plan_motion(const Geometry& geometry, const std::array<double, 2>& start,
                       const std::array<double, 2>& goal, const MotionSettings& settings) {
  validate(settings, "plan_motion");
  const auto t0 = std::chrono::steady_clock::now();
  MotionPlan out;
  auto finish = [&](MotionStatus st) {
    out.status = st;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  // impossible queries are answered before OMPL is set up
  if (!geometry.free(start[0], start[1])) return finish(MotionStatus::kInvalidStart);
  if (!geometry.free(goal[0], goal[1])) return finish(MotionStatus::kInvalidGoal);

  ompl::msg::setLogLevel(ompl::msg::LOG_NONE);  // statuses carry what the log would say
  auto space = std::make_shared<ob::RealVectorStateSpace>(2);
  const Rect b = geometry.bounds();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, b.x_min);
  bounds.setHigh(0, b.x_max);
  bounds.setLow(1, b.y_min);
  bounds.setHigh(1, b.y_max);
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  const ob::SpaceInformationPtr& si = ss.getSpaceInformation();
  ss.setStateValidityChecker([&geometry](const ob::State* s) {
    const double* p = xy(s);
    return geometry.free(p[0], p[1]);
  });
  si->setMotionValidator(std::make_shared<CapsuleValidator>(si, geometry));
  ob::ScopedState<ob::RealVectorStateSpace> s(space), g(space);
  s[0] = start[0];
  s[1] = start[1];
  g[0] = goal[0];
  g[1] = goal[1];
  ss.setStartAndGoalStates(s, g, settings.goal_tolerance);
  if (settings.planner == "rrtconnect")
    ss.setPlanner(std::make_shared<og::RRTConnect>(si));
  else if (settings.planner == "rrtstar")
    ss.setPlanner(std::make_shared<og::RRTstar>(si));
  else
    ss.setPlanner(std::make_shared<og::PRMstar>(si));
  if (settings.planner != "rrtconnect" && settings.cost_threshold > 0) {
    // an optimizing planner stops as soon as its best exact path meets the threshold
    auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    objective->setCostThreshold(ob::Cost(settings.cost_threshold));
    ss.setOptimizationObjective(objective);
  }

  const ob::PlannerStatus st = ss.solve(settings.time_limit);
  if (st != ob::PlannerStatus::EXACT_SOLUTION || !ss.haveExactSolutionPath()) {
    if (st == ob::PlannerStatus::APPROXIMATE_SOLUTION) return finish(MotionStatus::kApproximate);
    if (st == ob::PlannerStatus::INVALID_START) return finish(MotionStatus::kInvalidStart);
    if (st == ob::PlannerStatus::INVALID_GOAL) return finish(MotionStatus::kInvalidGoal);
    return finish(MotionStatus::kTimeout);
  }
  if (settings.simplify) ss.simplifySolution(std::max(0.0, settings.time_limit / 4));
  for (const ob::State* state : ss.getSolutionPath().getStates()) {
    const double* p = xy(state);
    out.path.push_back({p[0], p[1]});
  }
  out.length = path_length(out.path);
  return finish(MotionStatus::kExact);
}

double geodesic_length(const Geometry& geometry, const std::array<double, 2>& start,
                       const std::array<double, 2>& goal, double time_limit) {
  MotionSettings ms;
  ms.time_limit = time_limit;
  MotionPlan first = plan_motion(geometry, start, goal, ms);
  if (!first) return 0;
  ms.planner = "prmstar";
  ms.cost_threshold = 0.95 * first.length;
  MotionPlan better = plan_motion(geometry, start, goal, ms);
  return better && better.length < first.length ? better.length : first.length;
}

}  // namespace dgrl
