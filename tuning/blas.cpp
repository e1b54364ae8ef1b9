#include "tuning/blas.h"

#include <dlfcn.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <initializer_list>

namespace dgrl {
namespace {

// Variables that carry the override through the exec, so the new image can report it and never
// loops: DGRL_BLAS_DETECTED holds the core OpenBLAS picked by itself.
constexpr const char* kCoreVar = "OPENBLAS_CORETYPE";
constexpr const char* kDetectedVar = "DGRL_BLAS_DETECTED";

std::string openblas_core() {
  using CoreName = char* (*)();
  auto f = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  if (!f) return "";
  const char* name = f();
  return name ? name : "";
}

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// OpenBLAS's x86-64 cores that have at least AVX2 kernels. Anything else on an AVX2 CPU is a
// fallback; which set suits a given CPU best is left to OpenBLAS, or measured by `dgrl bench blas`.
bool in(const std::string& core, std::initializer_list<const char*> names) {
  std::string c = lower(core);
  for (const char* k : names)
    if (c == k) return true;
  return false;
}
bool has_avx512_kernels(const std::string& core) {
  return in(core, {"skylakex", "cooperlake", "sapphirerapids", "zen4"});
}
bool has_avx2_kernels(const std::string& core) {
  return has_avx512_kernels(core) || in(core, {"haswell", "zen", "zen2", "zen3", "excavator"});
}

// The kernel set this CPU can run: SkylakeX needs AVX-512 F/CD/BW/DQ/VL, Haswell AVX2 + FMA.
std::string best_core_for_cpu() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
      __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
      __builtin_cpu_supports("avx512vl"))
    return "SkylakeX";
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return "Haswell";
  return "";
}

}  // namespace

bool same_core(const std::string& a, const std::string& b) { return lower(a) == lower(b); }

std::vector<std::string> runnable_cores() {
  __builtin_cpu_init();
  std::vector<std::string> cores;
  if (__builtin_cpu_supports("sse3")) cores.push_back("Prescott");
  if (__builtin_cpu_supports("sse4.2")) cores.push_back("Nehalem");
  if (__builtin_cpu_supports("avx")) cores.push_back("SandyBridge");
  if (__builtin_cpu_supports("fma4")) cores.push_back("Piledriver");
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) cores.push_back("Haswell");
  if (best_core_for_cpu() == "SkylakeX") cores.push_back("SkylakeX");
  return cores;
}

std::string faster_core(const std::string& core, const std::string& cpu_best) {
  const bool avx2_only = has_avx2_kernels(core) && !has_avx512_kernels(core);
  return avx2_only && lower(cpu_best) == "skylakex" ? cpu_best : "";
}

void ensure_fast_blas_kernels(char** argv) {
  if (std::getenv(kCoreVar)) return;  // the user's (or our earlier exec's) choice stands
  std::string core = openblas_core();
  if (core.empty() || has_avx2_kernels(core)) return;
  std::string best = best_core_for_cpu();
  if (best.empty()) return;
  setenv(kCoreVar, best.c_str(), 1);
  setenv(kDetectedVar, core.c_str(), 1);
  std::fflush(nullptr);
  execv("/proc/self/exe", argv);
  std::fprintf(stderr,
               "warning: OpenBLAS uses its %s kernels on this CPU (exec to switch to %s "
               "failed: %s); set OPENBLAS_CORETYPE=%s for ~3x faster updates\n",
               core.c_str(), best.c_str(), std::strerror(errno), best.c_str());
  unsetenv(kCoreVar);
  unsetenv(kDetectedVar);
}

BlasKernels blas_kernels() {
  BlasKernels k;
  k.core = openblas_core();
  k.library = dlsym(RTLD_DEFAULT, "openblas_get_config") ? "OpenBLAS" : "other";
  const char* detected = std::getenv(kDetectedVar);
  if (detected && lower(detected) != lower(k.core)) k.detected = detected;
  k.user_set = std::getenv(kCoreVar) && !detected;
  const std::string best = best_core_for_cpu();
  k.fallback =
      k.library == "OpenBLAS" && !k.core.empty() && !has_avx2_kernels(k.core) && !best.empty();
  if (k.library == "OpenBLAS") k.faster = faster_core(k.core, best);
  return k;
}

std::string BlasKernels::describe() const {
  if (library != "OpenBLAS") return "BLAS: not OpenBLAS (libtorch may be slow)";
  std::string s = "BLAS: OpenBLAS " + (core.empty() ? std::string("(core unknown)") : core);
  if (!detected.empty()) s += " (OpenBLAS read this CPU as " + detected + "; set by dgrl)";
  if (fallback && user_set)
    s += " (pre-AVX2 kernels, as OPENBLAS_CORETYPE asks; `dgrl bench blas` times each set here)";
  else if (fallback)
    s += " (a fallback on this CPU; set OPENBLAS_CORETYPE=" + best_core_for_cpu() + ")";
  if (!faster.empty())
    s +=
        " (this CPU also runs the faster " + faster + " kernels: OPENBLAS_CORETYPE=" + faster + ")";
  return s;
}

}  // namespace dgrl
