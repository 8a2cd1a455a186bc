#include "io/read.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "texbake/error.h"
#include "io/image_library.h"
#include "io/exr.h"
#include "io/png.h"

namespace texbake::io {

namespace {

/// A PNG's chunk lengths against the file's size. libpng allocates (and
/// clears) an ancillary chunk's whole declared length before it reads it, so
/// a chunk claiming more bytes than the file has cost a 529-byte file the
/// fuzzer made 1.8 GB and 9 s before "hit end of file". Walking the chunk
/// headers (a seek from each to the next) finds that first; "" when the
/// chunks fit. `f`: the PNG, `size` bytes long, past its signature.
std::string pngChunkProblem(std::FILE* f, uint64_t size) {
    unsigned char head[8];
    for (uint64_t pos = 8; pos + 8 <= size && std::fseek(f, long(pos), SEEK_SET) == 0 && std::fread(head, 1, 8, f) == 8;) {
        const uint64_t length = uint64_t(head[0]) << 24 | uint64_t(head[1]) << 16 | uint64_t(head[2]) << 8 | head[3];
        std::string type;
        for (int k = 4; k < 8; ++k)
            type += head[k] >= 0x20 && head[k] < 0x7f ? char(head[k]) : '?';
        if (pos + 12 + length > size)
            return "PNG chunk " + type + " at byte " + std::to_string(pos) + " claims " + std::to_string(length) +
                   " bytes, but the file ends " + std::to_string(size - pos - 8) + " bytes after its header";
        if (type == "IEND") break;
        pos += 12 + length;
    }
    return "";
}

/// A JPEG's Photoshop IPTC block (an APP13 segment starting "Photoshop
/// 3.0\0", then "8BIM", resource 0x0404, 4 bytes, a 2-byte size, the IPTC
/// records) against its segment. OpenImageIO 2.4 takes the block's declared
/// size as given and reads that many bytes from the segment's buffer, so a
/// size past the segment's end is a heap over-read inside the library (the
/// fuzzer found one: 97 bytes past a 151-byte segment). Walking the marker
/// segments before the image data (a seek from each to the next) finds that
/// first; "" when the block fits or there is none. `f`: the JPEG, `size`
/// bytes long.
std::string jpegIptcProblem(std::FILE* f, uint64_t size) {
    unsigned char head[4];
    uint64_t pos = 2;
    while (pos + 4 <= size && std::fseek(f, long(pos), SEEK_SET) == 0 && std::fread(head, 1, 4, f) == 4) {
        if (head[0] != 0xFF) break;  // not a marker: libjpeg's own error
        if (head[1] == 0xFF) {       // fill byte
            pos += 1;
            continue;
        }
        const unsigned marker = head[1];
        if (marker == 0xDA || marker == 0xD9) break;  // the image data (metadata comes before it), or the end
        if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // markers without a segment
            pos += 2;
            continue;
        }
        const uint64_t length = uint64_t(head[2]) << 8 | head[3];  // counts its own two bytes
        if (length < 2) break;
        const uint64_t data = pos + 4, have = std::min<uint64_t>(length - 2, size - data);
        if (marker == 0xED) {
            static const char kHeader[] = "Photoshop 3.0";  // with its NUL: 14 bytes
            unsigned char block[26] = {};
            const size_t got = std::fread(block, 1, std::min<uint64_t>(have, 26), f);
            const bool photoshop = got >= 13 && std::memcmp(block, kHeader, 13) == 0 && (got == 13 || block[13] == 0);
            if (photoshop && got < 26)
                return "JPEG APP13 segment at byte " + std::to_string(pos) + " holds " + std::to_string(have) +
                       " bytes, too few for the Photoshop IPTC header it starts";
            if (photoshop && std::memcmp(block + 14, "8BIM", 4) == 0 && block[18] == 4 && block[19] == 4) {
                const uint64_t declared = uint64_t(block[24]) << 8 | block[25];
                if (26 + declared > have)
                    return "JPEG APP13 segment at byte " + std::to_string(pos) + ": its IPTC block claims " +
                           std::to_string(declared) + " bytes, but the segment holds " + std::to_string(have - 26) +
                           " after the block's header";
            }
        }
        pos = data + length - 2;
    }
    return "";
}

/// An OpenEXR header's attribute sizes against the file's size. OpenEXR
/// allocates an attribute's whole declared size before it reads it, so a
/// damaged size field costs gigabytes and seconds (the fuzzer found 1.3 GB
/// and 3.6 s for a 720-byte file). Walking the attributes (name, type, a
/// 32-bit size, the value) of the first header finds that first; "" when
/// they fit. `f`: the file, `size` bytes long, past its magic number.
std::string exrAttributeProblem(std::FILE* f, uint64_t size) {
    uint64_t pos = 8;  // magic number and version field
    for (int attribute = 0; attribute < 100000; ++attribute) {
        if (std::fseek(f, long(pos), SEEK_SET) != 0) return "";
        // name\0 type\0 (each at most 255 bytes with long names), then the size
        std::string text[2];
        for (std::string& t : text) {
            int c;
            while ((c = std::fgetc(f)) != EOF && c != 0 && t.size() < 256) t += char(c);
            if (c != 0) return "";  // the library's own error (end of file, a name too long)
            if (text[0].empty()) return "";  // the end of the header
        }
        unsigned char b[4];
        if (std::fread(b, 1, 4, f) != 4) return "";
        const int64_t length = int32_t(uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 | uint32_t(b[3]) << 24);
        const uint64_t value = pos + text[0].size() + text[1].size() + 2 + 4;
        if (length < 0 || value + uint64_t(length) > size)
            return "OpenEXR attribute " + text[0] + " at byte " + std::to_string(pos) + " claims " +
                   std::to_string(length) + " bytes, but the file ends " + std::to_string(size - value) +
                   " bytes after its size field";
        pos = value + uint64_t(length);
    }
    return "";
}

/// What a file's signature says it is, for the reader to pick.
enum class Signature { Png, Exr, Other };

/// What texbake checks of a file before any library reads it: a PNG's chunk
/// lengths against the file's size, which libpng would allocate; a JPEG's
/// IPTC block against its segment; an OpenEXR header's attribute sizes.
/// Throws Error(where, what + ": " + the problem). One open for all the
/// checks, and the signature it read is the reader's choice.
Signature checkStructure(const std::string& path, const std::string& where, const std::string& what) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) return Signature::Other;  // the library's to say why
    std::string problem;
    unsigned char head[8] = {};
    const size_t got = std::fread(head, 1, 8, f);
    const Signature kind = isPng(head, got) ? Signature::Png : isExr(head, got) ? Signature::Exr : Signature::Other;
    if (got >= 2 && std::fseek(f, 0, SEEK_END) == 0) {
        const long end = std::ftell(f);
        const uint64_t size = end > 0 ? uint64_t(end) : 0;
        if (kind == Signature::Png) problem = pngChunkProblem(f, size);
        else if (kind == Signature::Exr) problem = exrAttributeProblem(f, size);
        else if (head[0] == 0xFF && head[1] == 0xD8) problem = jpegIptcProblem(f, size);
    }
    std::fclose(f);
    if (!problem.empty()) throw Error(where, what + ": " + problem);
    return kind;
}

}  // namespace

std::string oneLine(const std::string& text) {
    size_t start = 0;
    while (start < text.size()) {
        size_t end = text.find('\n', start);
        if (end == std::string::npos) end = text.size();
        size_t a = text.find_first_not_of(" \t\r", start), b = text.find_last_not_of(" \t\r", end - 1);
        if (a != std::string::npos && a < end && b != std::string::npos && b >= a) return text.substr(a, b - a + 1);
        start = end + 1;
    }
    return "";
}

std::string ImageHeader::attribute(const std::string& name) const {
    for (const auto& [k, v] : attributes)
        if (k == name) return v;
    return "";
}

struct ImageReader::File {
    std::unique_ptr<PngFile> png;      // PNG: read here
    std::unique_ptr<ExrFile> exr;      // OpenEXR of the usual kinds: read here
    std::unique_ptr<LibraryFile> lib;  // anything else: the image library's
};

ImageReader::ImageReader(const std::string& path, const std::string& where, const std::string& what)
    : file_(std::make_unique<File>()), where_(where), what_(what) {
    // The file's own signature decides, not its name (OpenImageIO, too,
    // reads a JPEG named .png as the JPEG it is).
    const Signature kind = checkStructure(path, where, what);
    if (kind == Signature::Png) {
        file_->png = std::make_unique<PngFile>(path, where, what);
        header_ = file_->png->header();
        return;
    }
    if (kind == Signature::Exr) {
        file_->exr = std::make_unique<ExrFile>(path, where, what);
        if (file_->exr->handles()) {
            header_ = file_->exr->header();
            return;
        }
        file_->exr.reset();
    }
    file_->lib = imageLibrary().open(path, where, what, header_);
}

ImageReader::~ImageReader() = default;

void ImageReader::read(int channels, DType type, void* data) {
    if (file_->png) file_->png->read(channels, type, data);
    else if (file_->exr) file_->exr->read(channels, type, data);
    else file_->lib->read(channels, type, data);
}

int ImageReader::mipLevels() {
    return file_->png ? 1 : file_->exr ? file_->exr->mipLevels() : file_->lib->mipLevels();
}

}  // namespace texbake::io
