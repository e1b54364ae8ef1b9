// gtest's main, after the same BLAS kernel fix as the dgrl executable (tuning/blas.h): the learner
// tests would otherwise run their updates on OpenBLAS's SSE3 fallback on some CPUs.
#include <gtest/gtest.h>

#include "tuning/blas.h"
#include "tuning/heap.h"

int main(int argc, char** argv) {
  dgrl::ensure_fast_blas_kernels(argv);
  dgrl::keep_freed_memory_in_heap();  // as the dgrl executable does
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
