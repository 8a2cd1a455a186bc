// The checkerboards' and the dots' cell loops built for avx512 (flags in CMakeLists.txt).
#define TEXBAKE_KERNEL_NS avx512
#define TEXBAKE_KERNEL_ISA "avx512"
#include "textures/cells.inc"
