#pragma once
// Storing a batch's values into an output image (bake/store.cpp): a run of
// consecutive pixels of one row, channel by channel, in the image's dtype
// (8-bit sRGB codes by a table, half saturated at ±65504, the background
// where the camera ray missed), and the range of the values stored.

#include <cstddef>
#include <cstdint>

#include "io/formats.h"
#include "texbake/bake.h"

namespace texbake {

/// One output's channels for a batch: where each comes from and how it is
/// stored (packed and layered outputs read several nodes' channels).
struct Gathered {
    const float* c[io::kMaxFileChannels];
    float bg[io::kMaxFileChannels];   ///< the background where the camera ray missed
    bool srgb[io::kMaxFileChannels];
    bool half[io::kMaxFileChannels];  ///< a half channel of a float file: rounded to half
    int count = 0;
};

/// Stores n consecutive pixels of one row in `dtype`: channel values from
/// sample i0 on, the background where the camera ray missed.
void encodeRun(DType dtype, const Gathered& out, size_t i0, size_t n, const uint8_t* hit, uint8_t* dst);

/// The range of n pixels' values about to be stored (the same values as
/// encodeRun's), for clipping warnings and --stats.
void accumulateRange(const Gathered& out, size_t i0, size_t n, const uint8_t* hit, ValueRange& r);

}  // namespace texbake
