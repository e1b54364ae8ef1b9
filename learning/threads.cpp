#include "learning/threads.h"

#include <dlfcn.h>
#include <torch/utils.h>

#include <cstdlib>
#include <string>

#include "core/error.h"

namespace dgrl {
namespace {
int threads_ = 1;  // what set_compute_threads set last
}  // namespace

void pin_compute_threads() {
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  setenv("OMP_NUM_THREADS", "1", 0);
  set_compute_threads(1);
}

void set_compute_threads(int n) {
  if (n < 1) throw Error("compute threads: " + std::to_string(n) + " (must be >= 1)");
  // The threads go to OpenBLAS's matrix products and libtorch's own pool stays at one: with both
  // pools at two on a 2-core VM each spun while the other worked, and a 300-300 TD3 update ran
  // 5x slower than on one thread; OpenBLAS's threads alone made it 1.2x faster, and a
  // 1024-1024 one at batch 1024 1.7x (bench/results/threads.md). Without OpenBLAS, libtorch's
  // pool gets them.
  using SetThreads = void (*)(int);
  auto blas = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
  torch::set_num_threads(blas ? 1 : n);
  if (blas) blas(n);
  threads_ = n;
}

int compute_threads() { return threads_; }

bool blas_is_openblas() { return dlsym(RTLD_DEFAULT, "openblas_get_config") != nullptr; }

}  // namespace dgrl
