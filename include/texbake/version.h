#pragma once

namespace texbake {

/// texbake's version, e.g. "0.1.0".
const char* version();

/// The instruction set the hot loops run with: "sse2", "avx2" or "avx512"
/// (the best this CPU has, or TEXBAKE_ISA).
const char* isaName();

}  // namespace texbake
