#pragma once
// Compute threads of one process: libtorch's intra-op (OpenMP) pool and OpenBLAS's pool.
// pin_compute_threads() sets both to one, which dgrl's main does first: on the 2-core machines
// this project targets, parallelism usually comes from running several runs. A run that has the
// machine to itself asks for more with train.threads (set_compute_threads): the updates' matrix
// products then split over n OpenBLAS threads. OpenBLAS reads
// OPENBLAS_NUM_THREADS when it is loaded, before main(), so the variable alone is not enough:
// openblas_set_num_threads is looked up at run time (it is absent when the reference BLAS backs
// libtorch, in which case there is nothing to set).
namespace dgrl {

void pin_compute_threads();
// n >= 1 threads for libtorch and OpenBLAS (throws dgrl::Error otherwise). Results are
// reproducible for a fixed n; another n may change the last bits of libtorch's parallel sums.
void set_compute_threads(int n);
// what set_compute_threads set last (1 before any call)
int compute_threads();
// true when the loaded BLAS is OpenBLAS (the reference BLAS is ~20x slower)
bool blas_is_openblas();

}  // namespace dgrl
