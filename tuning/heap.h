#pragma once
// glibc's malloc serves blocks above its mmap threshold (128 KiB, raised on the fly up to
// 32 MiB) with fresh mmap()s and gives the top of the heap back to the kernel once more than
// the trim threshold of it is free. libtorch frees and reallocates every intermediate tensor of
// every update, so both send pages back to the kernel that the next update faults in again:
// HRAC's off-policy correction (15,360-row activations per manager update) took ~1.9M page
// faults per 1000 env steps and ran ~25% slower for it (bench/results/agents_cost.md).

namespace dgrl {

enum class HeapTuning {
  kApplied,     // freed blocks up to 32 MiB stay in the heap; up to 1 GiB of free top is kept
  kLeftToUser,  // GLIBC_TUNABLES sets glibc.malloc.* already: the user's settings stand
  kUnsupported  // not glibc, or mallopt refused
};

// Call once at the start of main(), before any large allocation. Costs memory only up to the
// process's own peak, which the kernel would hand out again anyway.
HeapTuning keep_freed_memory_in_heap();

}  // namespace dgrl
