#pragma once
// Reading image files through OpenImageIO, with every failure as one
// texbake error line. OIIO returns several lines for one failure (a truncated
// PNG gives "Read error: hit end of file", "PNG read error: IDAT: ...", "PNG
// library error"), and libpng also prints "libpng error: ..." straight to
// stderr; both are folded into one message here.

#include <OpenImageIO/imageio.h>

#include <memory>
#include <string>

namespace texbake::io {

/// The first non-empty line of an OIIO error text, trimmed ("" if none).
std::string oneLine(const std::string& text);

/// What texbake checks of a file before the image library reads it (so far:
/// a PNG's chunk lengths against the file's size, which libpng would
/// allocate). Throws Error(where, what + ": " + the problem). openForReading
/// calls it; so must any other reader.
void checkStructure(const std::string& path, const std::string& where, const std::string& what);

/// Opens PATH for reading. On failure throws Error(where, what + ": " + the
/// reason), e.g. "/nodes/img/filename: cannot read image a.png: Not a PNG file".
std::unique_ptr<OIIO::ImageInput> openForReading(const std::string& path, const std::string& where,
                                                 const std::string& what);

/// Reads subimage 0's first CHANNELS channels as TYPE into DATA; errors as
/// openForReading's.
void readPixels(OIIO::ImageInput& in, int channels, OIIO::TypeDesc type, void* data, const std::string& where,
                const std::string& what);

}  // namespace texbake::io
