#include "core/blas.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace dgrl
