#pragma once
// The small text formats texbake reads and writes outside JSON: a size
// WxH, a pixel rectangle X0,Y0,X1,Y1 and a part K/N. One parse each (and,
// where texbake writes one, its format), used by every validator and reader
// (the CLI's flags, the provenance a region render records and `stitch`
// reads). A parse returns false and why the text is not the format; the
// caller says where it was (a flag, a file's metadata).

#include <string>
#include <utility>

namespace texbake {

/// The largest side of an image texbake bakes or reads (/resolution's bound).
constexpr int kMaxSide = 1 << 20;

struct PixelSize {
    int width = 0, height = 0;
    std::pair<int, int> pair() const { return {width, height}; }
};

/// "WxH" (or "WXH"): two positive decimal integers, each at most kMaxSide.
bool parseSize(const std::string& text, PixelSize& out, std::string& why);
std::string formatSize(const PixelSize& s);

/// A pixel window, X1 and Y1 exclusive.
struct PixelRect {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    int width() const { return x1 - x0; }
    int height() const { return y1 - y0; }
};

/// "X0,Y0,X1,Y1", decimal, with 0 <= X0 < X1 and 0 <= Y0 < Y1.
bool parseRect(const std::string& text, PixelRect& out, std::string& why);
std::string formatRect(const PixelRect& r);

/// Part K of N (0-based).
struct Part {
    int k = 0, n = 1;
};

/// "K/N", decimal, with 0 <= K < N.
bool parsePart(const std::string& text, Part& out, std::string& why);

}  // namespace texbake
