#pragma once
// Wall time of the parts of a run (time/ columns): one steady clock for the trainer, the
// evaluator and the update schedule.
#include <chrono>

namespace dgrl {

using Clock = std::chrono::steady_clock;

// seconds since t0
inline double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace dgrl
