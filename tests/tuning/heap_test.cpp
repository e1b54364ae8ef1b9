// The heap tuning keeps freed pages with the process: allocating blocks of the size of HRAC's
// correction activations again after freeing them must not fault their pages in anew.
#include "tuning/heap.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace dgrl {
namespace {

long minor_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Faults taken by one round of an update's pattern: several large blocks alive at once, then
// all freed (libtorch's activations of one pass), measured on the third round. glibc by itself
// reuses a single freed block, but trims the heap when the freed blocks together pass twice the
// largest one, so every round faults all of them in again.
long faults_of_a_third_round(std::size_t bytes, int blocks) {
  long faults = -1;
  for (int round = 0; round < 3; ++round) {
    long before = minor_faults();
    std::vector<char*> p;
    for (int k = 0; k < blocks; ++k) {
      p.push_back(static_cast<char*>(std::malloc(bytes)));
      for (std::size_t i = 0; i < bytes; i += 4096) static_cast<volatile char*>(p.back())[i] = 1;
    }
    for (char* q : p) std::free(q);
    faults = minor_faults() - before;
  }
  return faults;
}

TEST(Heap, FreedBlocksAreReusedWithoutFaultingTheirPagesInAgain) {
  HeapTuning t = keep_freed_memory_in_heap();
  if (t != HeapTuning::kApplied) GTEST_SKIP() << "heap tuning not applied (not glibc or tunables)";
  const std::size_t bytes = 18u << 20;  // 15,360 x 300 floats
  // 6 x 4608 pages of 4 KiB fault in when the heap was trimmed in between (untuned glibc 2.36)
  EXPECT_LT(faults_of_a_third_round(bytes, 6), 100);
}

TEST(Heap, TheUsersGlibcTunablesStand) {
  const char* old = std::getenv("GLIBC_TUNABLES");
  std::string saved = old ? old : "";
  setenv("GLIBC_TUNABLES", "glibc.malloc.trim_threshold=0", 1);
  EXPECT_EQ(keep_freed_memory_in_heap(), HeapTuning::kLeftToUser);
  if (old)
    setenv("GLIBC_TUNABLES", saved.c_str(), 1);
  else
    unsetenv("GLIBC_TUNABLES");
}

}  // namespace
}  // namespace dgrl
