#pragma once
// GoalQuantizer: DGRL's goal abstraction as a part of its own. Goals in world units go to code
// tuples (one code per group, learning/vq.h) and a code tuple comes back as its prototype, the
// goal the decoder makes of its codewords. The agent (src/agent/trainer.h) owns the one
// quantizer of a run and hands it by reference to the parts that use it: the low-level learner,
// which trains it inside its update (learning/low_level.h), the graph builder, which turns
// replay into graph nodes, and the graph controller, which looks up the agent's and the goal's
// codes every step. Torch-free: callers pass plain arrays; the implementation is
// TorchGoalQuantizer (learning/goal_autoencoder.h).
#include <cstdint>
#include <memory>
#include <vector>

#include "core/code_tuple.h"
#include "core/goal_env.h"
#include "learning/settings.h"

namespace dgrl {

// How the codebooks are used, per group (logged as vq/used_codes and vq/perplexity).
struct VQStats {
  std::vector<int> used_codes;     // per group: codes with EMA count >= the dead threshold
  std::vector<double> perplexity;  // per group: exp(H(N / sum N)) of the EMA counts N
};

class GoalQuantizer {
 public:
  virtual ~GoalQuantizer() = default;

  virtual const VQSettings& settings() const = 0;
  virtual int goal_dim() const = 0;
  // Code tuples of n goals in world units (row-major n x goal_dim). No EMA step, no gradients.
  virtual void encode_batch(const double* goals, int n, std::vector<CodeTuple>* out) const = 0;
  CodeTuple encode(const double* goal) const;
  // A code tuple's prototype in world units (goal_dim). A tuple that does not fit the codebooks
  // (other than G codes, or a code outside 0..L-1) is a one-line dgrl::Error.
  virtual Vec decode(const CodeTuple& code) const = 0;
  // The prototypes of many code tuples at once (row-major codes.size() x goal_dim), one decoder
  // pass: every node of a graph, say. Equal to decode() row by row up to float rounding.
  virtual std::vector<double> prototypes(const std::vector<CodeTuple>& codes) const = 0;
  virtual VQStats stats() const = 0;
};

// The quantizer of a run: an autoencoder (encoder, FactorizedVQ, decoder) over the spec's goal
// bounds. It seeds torch's generator from the run's seed (its "networks" stream) and draws its
// networks first; the learner built over it draws its own networks from the same stream after
// them, as before the quantizer was a part of its own, so a seed's networks stay that seed's.
std::unique_ptr<GoalQuantizer> make_goal_quantizer(const EnvSpec& spec, const VQSettings& settings,
                                                   uint64_t seed);

}  // namespace dgrl
