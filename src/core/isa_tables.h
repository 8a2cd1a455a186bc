#pragma once
// The tables of a family of per-instruction-set loops: one `extern const`
// table per build (sse2, avx2, avx512), each defined by the family's
// <name>_<isa>.cpp; a family's lookup picks one with kernelsFor and
// chosenKernels (noise/kernels.h).

/// Declares the family's three tables `name` of type T.
#define TEXBAKE_PER_ISA_TABLES(T, name)  \
    namespace sse2 {                     \
    extern const T name;                 \
    }                                    \
    namespace avx2 {                     \
    extern const T name;                 \
    }                                    \
    namespace avx512 {                   \
    extern const T name;                 \
    }
