#include "learning/threads.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>

#include "tuning/blas.h"

namespace dgrl {

TEST(Threads, PinsLibtorchToOneThread) {
  pin_compute_threads();
  EXPECT_EQ(at::get_num_threads(), 1);
}

// libtorch must be backed by OpenBLAS (the reference BLAS is ~20x slower), running kernels that
// match the CPU: the test main applied the same fix as the dgrl executable.
TEST(Threads, OpenBlasRunsKernelsForThisCpu) {
  ASSERT_TRUE(blas_is_openblas());
  BlasKernels k = blas_kernels();
  EXPECT_EQ(k.library, "OpenBLAS");
  EXPECT_FALSE(k.core.empty());
  EXPECT_FALSE(k.fallback) << k.describe();
}

}  // namespace dgrl
