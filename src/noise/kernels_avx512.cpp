// The batch noise kernels built for avx512 (flags in CMakeLists.txt).
#define TEXBAKE_KERNEL_NS avx512
#define TEXBAKE_KERNEL_ISA "avx512"
#define TEXBAKE_KERNEL_VBMI 1
#include "noise/kernels.inc"
