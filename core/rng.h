#pragma once
// One seedable random stream whose whole state is a single 64-bit engine, so that it can be saved
// in a checkpoint and restored exactly. Distributions are computed here rather than with
// <random>'s distribution objects, which keep hidden state (e.g. the cached second normal) and
// differ between standard libraries.
#include <cstdint>
#include <random>
#include <string>

namespace dgrl {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) : engine_(seed) {}

  // uniform in [0, 1)
  double uniform() { return (engine_() >> 11) * 0x1.0p-53; }
  // uniform in [lo, hi)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // uniform integer in [0, n); n > 0
  uint64_t index(uint64_t n) {
    return static_cast<uint64_t>(uniform() * static_cast<double>(n)) % n;
  }
  // standard normal (Box-Muller, one value per call, no cached state)
  double normal();
  // raw 64-bit draw, e.g. to derive child seeds
  uint64_t next() { return engine_(); }

  // exact state as text, for checkpoints
  std::string state() const;
  void set_state(const std::string& s);

 private:
  std::mt19937_64 engine_;
};

// A child seed derived from a parent seed and a stream name, so that the env, sampling, networks
// and planner each get an independent but reproducible stream from one user seed.
uint64_t derive_seed(uint64_t seed, const std::string& stream);

}  // namespace dgrl
