#include "learning/threads.h"

#include <ATen/Parallel.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <thread>

#include "core/error.h"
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

// run_pair: both jobs run, on two threads when asked for, with the caller's grad mode; an
// exception from either comes back after both ended.
TEST(Threads, RunPairRunsBothWithTheCallersGradModeAndRethrows) {
  for (int n : {1, 2}) {
    set_compute_threads(n);
    int a = 0, b = 0;
    std::thread::id ta, tb;
    bool grad_b = true;
    {
      torch::NoGradGuard no_grad;
      run_pair([&] { a = 1, ta = std::this_thread::get_id(); },
               [&] {
                 b = 2, tb = std::this_thread::get_id();
                 grad_b = c10::GradMode::is_enabled();
               });
    }
    EXPECT_EQ(a, 1);
    EXPECT_EQ(b, 2);
    EXPECT_FALSE(grad_b) << n;
    EXPECT_EQ(ta == tb, n == 1) << n;
    bool other_ran = false;
    EXPECT_THROW(run_pair([&] { throw Error("a"); }, [&] { other_ran = true; }), Error);
    EXPECT_TRUE(other_ran);
    EXPECT_THROW(run_pair([] {}, [] { throw Error("b"); }), Error);
  }
  pin_compute_threads();
}

}  // namespace dgrl
