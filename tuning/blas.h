#pragma once
// OpenBLAS picks its compute kernels from the CPU's family and model numbers when it is loaded.
// Debian 12's OpenBLAS (0.3.21) does not know recent Xeons (seen: an AVX-512 "Intel Xeon
// Processor" VM) and falls back to its Prescott (SSE3) kernels: sgemm runs at 15 instead of
// 80 GFLOP/s, and a TD3 update 3x slower. The kernel table is chosen before main(), so the only
// clean fix is to set OPENBLAS_CORETYPE and exec the program again.
#include <string>
#include <vector>

namespace dgrl {

struct BlasKernels {
  std::string library;           // "OpenBLAS", or "other" when libtorch is backed by another BLAS
  std::string core;              // the kernel set in use (OpenBLAS's name), empty if unknown
  std::string detected;          // what OpenBLAS chose by itself, when dgrl overrode it
  bool fallback = false;         // OpenBLAS runs pre-AVX2 kernels on a CPU that has AVX2
  bool user_set = false;         // OPENBLAS_CORETYPE was set by the user, not by dgrl
  std::string faster;            // a faster kernel set this CPU runs (see faster_core), or empty
  std::string describe() const;  // one line for run headers and benchmark results
};

// When OpenBLAS fell back to pre-AVX2 kernels on a CPU with AVX2/AVX-512 and the user has not
// set OPENBLAS_CORETYPE, sets it and re-executes /proc/self/exe with the same argv (the pid
// stays, so parents and signals are unaffected). Returns only when nothing needs doing, or if
// the exec failed (then it goes on with the slow kernels and says so on stderr).
void ensure_fast_blas_kernels(char** argv);

BlasKernels blas_kernels();

// The kernel set to suggest when OpenBLAS runs AVX2-only kernels (`core`) on a CPU whose best set
// (`cpu_best`, as OpenBLAS names it) is SkylakeX; empty otherwise. Seen on an AVX-512 AMD EPYC
// (Zen 5) whose environment pins OPENBLAS_CORETYPE=Haswell: SkylakeX ran a 300-300 TD3 update
// 1.34x faster, with the same sgemm results. dgrl only suggests it: a set OPENBLAS_CORETYPE is
// the user's (or the machine's) choice, and an unset one on such a CPU is OpenBLAS's.
std::string faster_core(const std::string& core, const std::string& cpu_best);

// OpenBLAS's x86-64 kernel sets this CPU can run on the instructions it reports, oldest first:
// Prescott (SSE3), Nehalem (SSE4.2), SandyBridge (AVX), Haswell (AVX2 + FMA), SkylakeX (AVX-512
// F/CD/BW/DQ/VL), and Piledriver only where the CPU reports FMA4 (its sgemm kernel is FMA4
// code, which Zen 1 runs undocumented and later CPUs fault on). The newest is not always the
// fastest: on a 2-vCPU "AMD EPYC" VM (family 23, model 1, AVX2) SandyBridge ran sgemm 2.3x and a
// TD3 update 1.5x faster than the Zen set OpenBLAS chose. `dgrl bench blas` times each.
std::vector<std::string> runnable_cores();

// Whether two OpenBLAS core names are the same set: OpenBLAS's own names vary in case
// ("Sandybridge" for OPENBLAS_CORETYPE=SandyBridge).
bool same_core(const std::string& a, const std::string& b);

}  // namespace dgrl
