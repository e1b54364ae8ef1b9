#pragma once
// Pins libtorch (intra-op, OpenMP) and OpenBLAS to one thread each. On the 2-core machines this
// project targets, extra intra-op threads only oversubscribe the cores; parallelism comes from
// running several workers. OpenBLAS reads OPENBLAS_NUM_THREADS when it is loaded, before main(),
// so the variable alone is not enough: openblas_set_num_threads is looked up at run time (it is
// absent when the reference BLAS backs libtorch, in which case there is nothing to pin).
namespace dgrl {

void pin_compute_threads();
// true when the loaded BLAS is OpenBLAS (the reference BLAS is ~20x slower)
bool blas_is_openblas();

}  // namespace dgrl
