#include "learning/goal_quantizer.h"

#include "learning/goal_autoencoder.h"

namespace dgrl {

CodeTuple GoalQuantizer::encode(const double* goal) const {
  std::vector<CodeTuple> out;
  encode_batch(goal, 1, &out);
  return out[0];
}

std::unique_ptr<GoalQuantizer> make_goal_quantizer(const EnvSpec& spec, const VQSettings& settings,
                                                   uint64_t seed) {
  return std::make_unique<TorchGoalQuantizer>(spec, settings, seed);
}

}  // namespace dgrl
