// The checkerboards' and the dots' cell loops built for sse2 (flags in CMakeLists.txt).
#define TEXBAKE_KERNEL_NS sse2
#define TEXBAKE_KERNEL_ISA "sse2"
#include "textures/cells.inc"
