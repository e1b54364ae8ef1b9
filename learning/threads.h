#pragma once
// Compute threads of one process. pin_compute_threads() sets libtorch's intra-op pool and
// OpenBLAS's pool to one thread, which dgrl's main does first: on the 2-core machines this
// project targets, parallelism usually comes from running several runs. A run that has the
// machine to itself asks for two with train.threads (set_compute_threads(2)): the updates then
// run their independent halves side by side (run_pair: the twin critics and their targets), each
// on one thread with one-thread matrix products, so the numbers are one thread's, bit for bit.
// Splitting each matrix product over OpenBLAS's threads instead made the updates of a training
// run slower at these sizes, not faster (bench/results/cores_1m.md). OpenBLAS reads
// OPENBLAS_NUM_THREADS when it is loaded, before main(), so the variable alone is not enough:
// openblas_set_num_threads is looked up at run time (it is absent when the reference BLAS backs
// libtorch, in which case there is nothing to set).
#include <functional>

namespace dgrl {

void pin_compute_threads();
// n = 1 or 2 compute threads (throws dgrl::Error otherwise); libtorch and OpenBLAS stay at one
// thread each, and n = 2 lets run_pair use a helper thread. The numbers do not depend on n.
void set_compute_threads(int n);
// what set_compute_threads set last (1 before any call)
int compute_threads();
// Runs a on the calling thread and b on the helper thread, and returns when both are done, with
// libtorch's grad mode of the caller in both; an exception from either is rethrown after both
// ended. With one compute thread, a then b on the caller. a and b must not share anything that
// either writes (two disjoint autograd graphs are fine: libtorch's CPU backward runs on the
// thread that calls it).
void run_pair(const std::function<void()>& a, const std::function<void()>& b);
// true when the loaded BLAS is OpenBLAS (the reference BLAS is ~20x slower)
bool blas_is_openblas();

}  // namespace dgrl
