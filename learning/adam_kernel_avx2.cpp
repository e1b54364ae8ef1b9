// Adam's kernel for avx2 (learning/adam_kernel.inc).
#define KERNEL_NAME step_avx2
#include "learning/adam_kernel.inc"
