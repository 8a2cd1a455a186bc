#pragma once
// The provenance of formats that keep no arbitrary attributes (TIFF, .tx,
// JPEG, HDR): one JSON object of the texbake:* keys in their one text field,
// ImageDescription, after a mark, written by oiio_write.cpp and unpacked by
// oiio_read.cpp into the header's attributes.

#include <cstdio>
#include <string>

namespace texbake::io {

constexpr const char* kProvenanceMark = "texbake provenance ";
/// The Radiance header variable that holds it in an HDR file.
constexpr const char* kHdrProvenanceVariable = "TEXBAKE_PROVENANCE";

/// s as a JSON string literal (quotes, backslashes and control characters escaped).
inline std::string jsonString(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += char(c);
        } else if (c < 0x20) {
            char b[8];
            std::snprintf(b, sizeof b, "\\u%04x", c);
            out += b;
        } else {
            out += char(c);
        }
    }
    return out + "\"";
}

}  // namespace texbake::io
