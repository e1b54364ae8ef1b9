#include "tuning/heap.h"

#include <cstdlib>
#include <cstring>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace dgrl {

HeapTuning keep_freed_memory_in_heap() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  if (tunables && std::strstr(tunables, "glibc.malloc.")) return HeapTuning::kLeftToUser;
#if defined(__GLIBC__)
  // 32 MiB is the largest mmap threshold glibc accepts on 64-bit; larger blocks (replay
  // buffers, allocated once) keep their own mappings and go back to the kernel when freed.
  constexpr int kMmapThreshold = 32 << 20;
  constexpr int kTrimThreshold = 1 << 30;
  if (mallopt(M_MMAP_THRESHOLD, kMmapThreshold) == 1 &&
      mallopt(M_TRIM_THRESHOLD, kTrimThreshold) == 1)
    return HeapTuning::kApplied;
#endif
  return HeapTuning::kUnsupported;
}

}  // namespace dgrl
