#pragma once
// OpenBLAS picks its compute kernels from the CPU's family and model numbers when it is loaded.
// Debian 12's OpenBLAS (0.3.21) does not know recent Xeons (seen: an AVX-512 "Intel Xeon
// Processor" VM) and falls back to its Prescott (SSE3) kernels: sgemm runs at 15 instead of
// 80 GFLOP/s, and a TD3 update 3x slower. The kernel table is chosen before main(), so the only
// clean fix is to set OPENBLAS_CORETYPE and exec the program again.
#include <string>

namespace dgrl {

struct BlasKernels {
  std::string library;           // "OpenBLAS", or "other" when libtorch is backed by another BLAS
  std::string core;              // the kernel set in use (OpenBLAS's name), empty if unknown
  std::string detected;          // what OpenBLAS chose by itself, when dgrl overrode it
  bool fallback = false;         // OpenBLAS runs pre-AVX2 kernels on a CPU that has AVX2
  std::string describe() const;  // one line for run headers and benchmark results
};

// When OpenBLAS fell back to pre-AVX2 kernels on a CPU with AVX2/AVX-512 and the user has not
// set OPENBLAS_CORETYPE, sets it and re-executes /proc/self/exe with the same argv (the pid
// stays, so parents and signals are unaffected). Returns only when nothing needs doing, or if
// the exec failed (then it goes on with the slow kernels and says so on stderr).
void ensure_fast_blas_kernels(char** argv);

BlasKernels blas_kernels();

}  // namespace dgrl
