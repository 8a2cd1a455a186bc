#pragma once
// A family of per-instruction-set loops (the camera's, the noise kernels',
// ...): one table of function pointers per build, each defined by the
// family's .inc compiled with that build's flags (texbake_isa_family in
// CMakeLists.txt), and one lookup that picks the best build the chosen level
// can run (core/isa.h). A table's first member is `const char* isa`, the
// build's name.
//
//   TEXBAKE_PER_ISA_TABLES(CameraKernels, kCameraKernels)   // in the header
//   texbake_isa_family(NAME camera INC geometry/camera.inc ...)  // CMakeLists.txt
//
// declare the tables and define (in a generated file) `const CameraKernels* cameraKernelsFor(const
// char* build)` (null where this program or CPU lacks the build) and `const
// CameraKernels& cameraKernels()`; the family is listed by `texbake
// --version` under its name.

#include <array>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "core/isa.h"

namespace texbake::isa {

/// A family's tables, by Build (null where the family has no such build).
template <typename T>
using Tables = std::array<const T*, kBuilds>;

/// The family's table named `build` if this program has it and the CPU can
/// run it (TEXBAKE_ISA aside: tests compare every build the CPU has).
template <typename T>
const T* tableFor(const Tables<T>& tables, const char* build) {
    for (int b = 0; b < kBuilds; ++b)
        if (tables[b] && !std::strcmp(build, buildName(Build(b))))
            return int(needs(Build(b))) <= int(cpu()) ? tables[b] : nullptr;
    return nullptr;
}

/// The best of the family's builds the chosen level runs.
template <typename T>
const T& bestTable(const Tables<T>& tables) {
    const T* best = tables[0];
    for (int b = 1; b < kBuilds; ++b)
        if (tables[b] && int(needs(Build(b))) <= int(chosen())) best = tables[b];
    return *best;
}

/// The families, each with a function naming the build it uses, for
/// `texbake --version` (registered by TEXBAKE_ISA_FAMILY at start-up).
std::vector<std::pair<const char*, const char* (*)()>>& families();
inline bool registerFamily(const char* family, const char* (*build)()) {
    families().emplace_back(family, build);
    return true;
}

}  // namespace texbake::isa

#if defined(__x86_64__)
/// Declares a family's tables `name` of type T, one per build (a family
/// defines those of the builds it has: cmake/texbakeIsa.cmake).
#define TEXBAKE_PER_ISA_TABLES(T, name) \
    namespace base {                    \
    extern const T name;                \
    }                                   \
    namespace avx2 {                    \
    extern const T name;                \
    }                                   \
    namespace avx512 {                  \
    extern const T name;                \
    }                                   \
    namespace avx512vbmi {              \
    extern const T name;                \
    }
#else
#define TEXBAKE_PER_ISA_TABLES(T, name) \
    namespace base {                    \
    extern const T name;                \
    }
#endif

/// Defines a family's lookups from its tables (an isa::Tables<T> expression,
/// in parentheses): generated for each family by texbake_isa_family.
#define TEXBAKE_ISA_FAMILY(T, tables, lookup, family)                                                     \
    const T* lookup##For(const char* build) { return ::texbake::isa::tableFor<T>(tables, build); }         \
    const T& lookup() {                                                                                   \
        static const T& chosen = ::texbake::isa::bestTable<T>(tables);                                    \
        return chosen;                                                                                    \
    }                                                                                                     \
    namespace {                                                                                           \
    [[maybe_unused]] const bool lookup##Registered =                                                      \
        ::texbake::isa::registerFamily(family, [] { return lookup().isa; });                              \
    }
