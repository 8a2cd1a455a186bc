// The checkerboards' and the dots' cell loops built for avx2 (flags in CMakeLists.txt).
#define TEXBAKE_KERNEL_NS avx2
#define TEXBAKE_KERNEL_ISA "avx2"
#include "textures/cells.inc"
