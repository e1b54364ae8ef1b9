// Adam's kernel for baseline x86-64 (SSE2) (learning/adam_kernel.inc).
#define KERNEL_NAME step_generic
#include "learning/adam_kernel.inc"
