#pragma once
// The arithmetic of one Adam step over one parameter's float buffers, compiled once per
// instruction set (adam_kernel.inc in adam_kernel_{generic,avx2,avx512}.cpp) and chosen at run
// time for the CPU. No torch types: FusedAdam (adam.h) calls it with its buffers.
//
// Why: the step's square root and two divisions ran four floats at a time (the project builds
// for baseline x86-64) and took ~7% of a 300-300 TD3 update (bench/results/adam_kernel.md). Each
// version runs the same IEEE operations on each element in the same order, with contraction into
// fused multiply-adds off, so every version gives the same bits (tests/learning/adam_test.cpp).
#include <cstdint>

namespace dgrl::adam_kernel {

struct Step {
  float b1, b2;      // beta1, beta2
  float omb1, omb2;  // 1 - beta1, 1 - beta2, each rounded from double as torch does
  float wd;          // L2 weight decay added to the gradient (0: none)
  float eps;
  float step_size;  // lr / (1 - beta1^t)
  float sqrt_bc2;   // sqrt(1 - beta2^t)
};

using Fn = void (*)(const Step& s, float* w, float* m, float* v, const float* g, int64_t n);

// The kernel of each instruction set; a null pointer for one this build or CPU lacks.
Fn generic();
Fn avx2();
Fn avx512();
// The widest one this CPU runs (the environment's DGRL_ADAM_KERNEL=generic|avx2|avx512 picks one,
// for benchmarks), and its name.
Fn best();
const char* best_name();

}  // namespace dgrl::adam_kernel
