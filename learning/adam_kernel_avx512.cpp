// Adam's kernel for avx512 (learning/adam_kernel.inc).
#define KERNEL_NAME step_avx512
#include "learning/adam_kernel.inc"
