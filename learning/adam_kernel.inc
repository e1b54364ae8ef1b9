// The body of an Adam kernel, included by one source file per instruction set, each compiled with
// its -m flags and -ffp-contract=off (learning/CMakeLists.txt). KERNEL_NAME names its function.
// The expressions are adam.cpp's scalar ones before this file existed, operation for operation:
// torch.optim.Adam's m = b1 m + (1-b1) g, v = b2 v + (1-b2) g g, w -= lr' m / (sqrt(v)/sqrt(bc2)
// + eps).
#include <cmath>

#include "learning/adam_kernel.h"

namespace dgrl::adam_kernel {

void KERNEL_NAME(const Step& s, float* __restrict w, float* __restrict m, float* __restrict v,
                 const float* __restrict g, int64_t n) {
  const float b1 = s.b1, b2 = s.b2, omb1 = s.omb1, omb2 = s.omb2, wd = s.wd, eps = s.eps;
  const float step_size = s.step_size, sqrt_bc2 = s.sqrt_bc2;
  if (wd != 0.0f) {
    for (int64_t j = 0; j < n; ++j) {
      const float gj = g[j] + wd * w[j];
      m[j] = b1 * m[j] + omb1 * gj;
      v[j] = b2 * v[j] + omb2 * gj * gj;
      w[j] -= step_size * m[j] / (std::sqrt(v[j]) / sqrt_bc2 + eps);
    }
  } else {
    for (int64_t j = 0; j < n; ++j) {
      const float gj = g[j];
      m[j] = b1 * m[j] + omb1 * gj;
      v[j] = b2 * v[j] + omb2 * gj * gj;
      w[j] -= step_size * m[j] / (std::sqrt(v[j]) / sqrt_bc2 + eps);
    }
  }
}

}  // namespace dgrl::adam_kernel
