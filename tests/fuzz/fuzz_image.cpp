// libFuzzer target: arbitrary bytes as an image file through what the image
// node does with one — header checks, read + decode, the MIP pyramid, and
// point, bilinear, trilinear and EWA lookups (wide, thin, huge and NaN
// footprints, every wrap mode). An Error is the expected outcome for most
// inputs; a crash, hang, leak or sanitizer report is a bug.
//
// The first byte picks the file's extension (png, jpg, tif, exr, hdr) so the
// matching OpenImageIO reader sees the rest; scripts/fuzz.sh builds the seeds
// (small valid files of each format and their truncations).

#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <string>

#include "image/ewa.h"
#include "image/image_cache.h"
#include "texbake/error.h"
#include "core/limits.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1 || size > 1 << 20) return 0;
    static const char* const ext[] = {".png", ".jpg", ".tif", ".exr", ".hdr"};
    // Up to 256² texels: a mutated header claiming a huge image is refused by
    // the limit before anything is decoded (as --limit does for users), and
    // the fuzzer stays fast where it matters (the decoders' error paths).
    // Only the reader the extension names: texbake (like OIIO) otherwise
    // tries every reader on a file its own cannot open, and LibRaw's
    // start-up alone would take most of the time of an input.
    static const bool once = OIIO::attribute("try_all_readers", 0);
    (void)once;
    const std::string path = "/tmp/texbake_fuzz_image_" + std::to_string(::getpid()) + ext[data[0] % 5];
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data + 1), std::streamsize(size - 1));
    }
    try {
        const texbake::ImageInfo info = texbake::readImageHeader(path, 1 << 16, "fuzz");
        texbake::Decoding d = texbake::parseDecoding("", info.eightBit, info.taggedLinear, "fuzz");
        if (data[0] & 8) d = texbake::parseDecoding("gamma 2.2", info.eightBit, false, "fuzz");
        // Not the shared cache: every input is read afresh. The file's own
        // channels (the node's "channel" choices run on the same texels).
        texbake::CachedImage image(info, d, texbake::ChannelChoice::Auto);
        const texbake::MipMap& mip = image.mipmap("fuzz");
        float v[4];
        texbake::EwaScratch scratch;
        const float s[] = {0.5f, -3.25f, 1e9f, NAN, 0.999999f, 0.0f};
        const float t[] = {0.5f, 7.5f, -1e9f, 0.25f, INFINITY, 1.0f};
        const float dx[] = {0.01f, 0.5f, 1e-9f, NAN, 0.0f, 1e30f};
        const float dy[] = {0.0f, 1e-4f, 2.0f, 0.1f, 0.0f, -1e30f};
        const size_t n = sizeof(s) / sizeof(s[0]);
        float out[n * 3];
        for (texbake::Wrap w : {texbake::Wrap::Repeat, texbake::Wrap::Black, texbake::Wrap::Clamp}) {
            for (size_t i = 0; i < n; ++i) {
                mip.point(s[i], t[i], w, v);
                mip.bilinear(0, s[i], t[i], w, v);
                mip.bilinear(mip.levels() - 1, s[i], t[i], w, v);
                mip.trilinear(s[i], t[i], std::abs(dx[i]), w, v);
                for (int kind = 0; kind < 3; ++kind) mip.pbrtLevel(kind, kind == 2 && (data[0] & 16), s[i], t[i], dx[i], w, v);
            }
            mip.ewaBatch(s, t, dx, dy, dy, dx, n, 8.0f, w, out, scratch);
        }
    } catch (const texbake::Error&) {
    }
    std::remove(path.c_str());  // each run of the fuzzer left up to five of these in /tmp
    return 0;
}
