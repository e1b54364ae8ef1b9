#include "tuning/blas.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace dgrl {
namespace {

TEST(Blas, SuggestsSkylakeXKernelsOnlyWhereAvx2OnesRunOnAnAvx512Cpu) {
  EXPECT_EQ(faster_core("Haswell", "SkylakeX"), "SkylakeX");
  EXPECT_EQ(faster_core("ZEN", "SkylakeX"), "SkylakeX");  // OpenBLAS's names vary in case
  EXPECT_EQ(faster_core("SkylakeX", "SkylakeX"), "");     // already the AVX-512 kernels
  EXPECT_EQ(faster_core("CooperLake", "SkylakeX"), "");   // an AVX-512 set of its own
  EXPECT_EQ(faster_core("Haswell", "Haswell"), "");       // the CPU has no AVX-512
  EXPECT_EQ(faster_core("Prescott", "SkylakeX"), "");     // a fallback: dgrl switches by itself
}

TEST(Blas, TheDescriptionNamesTheKernelsAndAnyFasterSet) {
  BlasKernels k;
  k.library = "OpenBLAS";
  k.core = "Haswell";
  EXPECT_EQ(k.describe(), "BLAS: OpenBLAS Haswell");
  k.faster = "SkylakeX";
  EXPECT_EQ(k.describe(),
            "BLAS: OpenBLAS Haswell (this CPU also runs the faster SkylakeX kernels: "
            "OPENBLAS_CORETYPE=SkylakeX)");
}

TEST(Blas, ASetTheUserChoseIsNotCalledAFallback) {
  BlasKernels k;
  k.library = "OpenBLAS";
  k.core = "Sandybridge";
  k.fallback = true;  // pre-AVX2 kernels on an AVX2 CPU
  EXPECT_EQ(k.describe().rfind("BLAS: OpenBLAS Sandybridge (a fallback on this CPU", 0), 0u);
  k.user_set = true;  // SandyBridge ran 1.5x faster than the AVX2 sets on one AMD VM
  EXPECT_EQ(k.describe(),
            "BLAS: OpenBLAS Sandybridge (pre-AVX2 kernels, as OPENBLAS_CORETYPE asks; `dgrl "
            "bench blas` times each set here)");
}

TEST(Blas, TheRunnableSetsFollowTheCpusInstructions) {
  const std::vector<std::string> cores = runnable_cores();
  ASSERT_FALSE(cores.empty());  // every x86-64 CPU dgrl builds on has SSE3
  EXPECT_EQ(cores.front(), "Prescott");
  auto has = [&](const char* c) { return std::find(cores.begin(), cores.end(), c) != cores.end(); };
  __builtin_cpu_init();
  EXPECT_EQ(has("SandyBridge"), __builtin_cpu_supports("avx") != 0);
  EXPECT_EQ(has("Haswell"), __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"));
  EXPECT_EQ(has("Piledriver"), __builtin_cpu_supports("fma4") != 0);  // FMA4 code: never without
  if (has("SkylakeX")) {
    EXPECT_TRUE(__builtin_cpu_supports("avx512f"));
  }
}

}  // namespace
}  // namespace dgrl
