#include "core/text_formats.h"

#include <vector>

namespace texbake {

namespace {

constexpr long long kIntMax = 2147483647;  // what an int holds: the windows' and parts' numbers

/// Splits text at each `sep` into decimal integers in [0, 2⁶²): false where
/// a piece is empty, has anything but digits, or is too long to hold.
bool decimals(const std::string& text, const std::string& seps, std::vector<long long>& out) {
    out.clear();
    size_t start = 0;
    while (true) {
        const size_t end = text.find_first_of(seps, start);
        const std::string piece = text.substr(start, end == std::string::npos ? std::string::npos : end - start);
        if (piece.empty() || piece.size() > 18 || piece.find_first_not_of("0123456789") != std::string::npos)
            return false;
        out.push_back(std::stoll(piece));
        if (end == std::string::npos) return true;
        start = end + 1;
    }
}

}  // namespace

bool parseSize(const std::string& text, PixelSize& out, std::string& why) {
    // Each side read whole (no wrap-around: 99999999999 is too large, not
    // 1215752191) and held to /resolution's bound.
    std::vector<long long> v;
    if (!decimals(text, "xX", v) || v.size() != 2 || v[0] <= 0 || v[1] <= 0) {
        why = text + " is not WxH with positive integers, e.g. 512x512";
        return false;
    }
    for (long long side : v)
        if (side > kMaxSide) {
            why = "each side must be at most " + std::to_string(kMaxSide) + " pixels, as in /resolution (" +
                  std::to_string(side) + " is larger)";
            return false;
        }
    out = {int(v[0]), int(v[1])};
    return true;
}

std::string formatSize(const PixelSize& s) { return std::to_string(s.width) + "x" + std::to_string(s.height); }

bool parseRect(const std::string& text, PixelRect& out, std::string& why) {
    std::vector<long long> v;
    if (!decimals(text, ",", v) || v.size() != 4 || v[2] <= v[0] || v[3] <= v[1] || v[2] > kIntMax ||
        v[3] > kIntMax) {
        why = text + " is not X0,Y0,X1,Y1 with 0 <= X0 < X1 and 0 <= Y0 < Y1 (pixels, X1 and Y1 exclusive)";
        return false;
    }
    out = {int(v[0]), int(v[1]), int(v[2]), int(v[3])};
    return true;
}

std::string formatRect(const PixelRect& r) {
    return std::to_string(r.x0) + "," + std::to_string(r.y0) + "," + std::to_string(r.x1) + "," +
           std::to_string(r.y1);
}

bool parsePart(const std::string& text, Part& out, std::string& why) {
    std::vector<long long> v;
    if (!decimals(text, "/", v) || v.size() != 2 || v[1] < 1 || v[0] >= v[1] || v[1] > kIntMax) {
        why = text + " is not K/N with 0 <= K < N";
        return false;
    }
    out = {int(v[0]), int(v[1])};
    return true;
}

}  // namespace texbake
