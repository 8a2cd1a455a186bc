// The 8-bit sRGB encode loop built for sse2 (flags in CMakeLists.txt).
#define TEXBAKE_KERNEL_NS sse2
#define TEXBAKE_KERNEL_ISA "sse2"
#include "bake/encode.inc"
