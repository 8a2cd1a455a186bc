#include "io/png.h"

#include <png.h>
#include <zlib.h>

#include <cmath>
#include <csetjmp>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>

#include "texbake/error.h"
#include "io/write.h"

namespace texbake::io {

namespace {

/// libpng reports an error by calling this, which must not return: the
/// message is kept for texbake's error line and control goes back to the
/// setjmp of the function that started the call (nothing with a
/// destructor lives between them). Warnings are dropped, as OpenImageIO
/// dropped them.
struct PngErrors {
    char message[256] = "";
};

void onError(png_structp png, png_const_charp text) {
    auto* e = static_cast<PngErrors*>(png_get_error_ptr(png));
    if (e && text) std::snprintf(e->message, sizeof e->message, "%s", text);
    png_longjmp(png, 1);
}

void onWarning(png_structp, png_const_charp) {}

/// SOURCE_DATE_EPOCH as the PNG time the writer records (sourceDate).
bool reproducibleTime(png_time& t) {
    std::tm tm{};
    if (!sourceDate(tm)) return false;
    t.year = png_uint_16(tm.tm_year + 1900);
    t.month = png_byte(tm.tm_mon + 1);
    t.day = png_byte(tm.tm_mday);
    t.hour = png_byte(tm.tm_hour);
    t.minute = png_byte(tm.tm_min);
    t.second = png_byte(tm.tm_sec);
    return true;
}

struct WriteJob {
    std::FILE* file;
    const BakedImage* img;
    png_text* texts;
    int textCount;
    bool hasTime;
    png_time time;
    int level;
    std::string colorSpace;
};

/// The libpng calls, in a function of their own so that the longjmp of an
/// error skips no destructor. Returns false with `errors` filled on failure.
bool writeRaw(const WriteJob& job, PngErrors& errors) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &errors, onError, onWarning);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, info ? &info : nullptr);
        return false;
    }
    const BakedImage& img = *job.img;
    static const int kColour[5] = {0, PNG_COLOR_TYPE_GRAY, PNG_COLOR_TYPE_GRAY_ALPHA, PNG_COLOR_TYPE_RGB,
                                   PNG_COLOR_TYPE_RGB_ALPHA};
    const int depth = img.dtype == DType::UInt16 ? 16 : 8;
    png_init_io(png, job.file);
    png_set_IHDR(png, info, png_uint_32(img.width), png_uint_32(img.height), depth, kColour[img.channels],
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_compression_level(png, job.level);
    png_set_compression_strategy(png, Z_DEFAULT_STRATEGY);  // as OpenImageIO asked (libpng would pick Z_FILTERED)
    if (job.colorSpace == "sRGB") png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_ABSOLUTE);
    else if (job.colorSpace == "Linear") png_set_gAMA(png, info, 1.0);
    png_set_oFFs(png, info, 0, 0, PNG_OFFSET_PIXEL);
    if (job.hasTime) png_set_tIME(png, info, &job.time);
    if (job.textCount) png_set_text(png, info, job.texts, job.textCount);
    png_write_info(png, info);
    if (depth == 16) png_set_swap(png);  // uint16 in memory is little-endian, PNG big-endian
    const size_t row = size_t(img.width) * img.channels * (depth / 8);
    for (int y = 0; y < img.height; ++y)
        png_write_row(png, const_cast<png_bytep>(img.bytes.data() + row * size_t(y)));
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

struct ReadJob {
    std::FILE* file;
    ImageHeader* header;             ///< filled when `pixels` is null
    std::vector<uint8_t>* pixels;    ///< null: the header only, nothing decoded
    int* bytesPerSample;
};

/// Reads a PNG's header (the chunks before its pixels, as OpenImageIO's
/// header held) or decodes the whole image (see writeRaw for why a function
/// of its own). The header's strings and vectors are filled after the last
/// libpng call that can fail, so an error leaves nothing half-built to be
/// skipped.
/// The decode's buffers, owned by the caller's frame so that the error path
/// (a longjmp back into readRaw) can free what was allocated before it.
struct DecodeBuffers {
    png_bytep rows = nullptr;       ///< the pixels
    png_bytep* pointers = nullptr;  ///< one per row, into `rows`
    ~DecodeBuffers() {
        std::free(rows);
        std::free(pointers);
    }
};

bool readRaw(const ReadJob& job, PngErrors& errors, DecodeBuffers& buffers) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &errors, onError, onWarning);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
        return false;  // `buffers` frees what was allocated
    }
    png_init_io(png, job.file);
    png_read_info(png, info);
    png_uint_32 w = 0, h = 0;
    int depth = 0, colour = 0, interlace = 0;
    png_get_IHDR(png, info, &w, &h, &depth, &colour, &interlace, nullptr, nullptr);
    // As OpenImageIO read them: palettes to RGB, grey below 8 bits to 8,
    // tRNS to an alpha channel, 16 bits kept (in native byte order).
    png_set_expand(png);
    if (depth == 16) png_set_swap(png);
    if (interlace != PNG_INTERLACE_NONE) png_set_interlace_handling(png);
    png_read_update_info(png, info);
    const int channels = png_get_channels(png, info);
    const int bytes = png_get_bit_depth(png, info) == 16 ? 2 : 1;
    const size_t rowBytes = png_get_rowbytes(png, info);
    if (size_t(w) * channels * bytes != rowBytes) png_error(png, "unexpected row size");
    *job.bytesPerSample = bytes;
    if (job.pixels) {
        // The caller has checked the size the header gave against its limits.
        buffers.rows = static_cast<png_bytep>(std::malloc(rowBytes * h ? rowBytes * h : 1));
        buffers.pointers = static_cast<png_bytep*>(std::malloc(sizeof(png_bytep) * (h ? h : 1)));
        if (!buffers.rows || !buffers.pointers) png_error(png, "out of memory");
        for (png_uint_32 y = 0; y < h; ++y) buffers.pointers[y] = buffers.rows + rowBytes * y;
        png_read_image(png, buffers.pointers);
        png_read_end(png, nullptr);
        png_destroy_read_struct(&png, &info, nullptr);
        job.pixels->assign(buffers.rows, buffers.rows + rowBytes * h);
        return true;
    }
    // Only the header: everything that can fail is done, now the C++ side.
    ImageHeader& hd = *job.header;
    hd.width = int(w);
    hd.height = int(h);
    hd.channels = channels;
    hd.dtype = bytes == 2 ? DType::UInt16 : DType::UInt8;
    hd.typeName = bytes == 2 ? "uint16" : "uint8";
    static const char* const kNames[5][4] = {{}, {"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    for (int c = 0; c < channels; ++c) {
        hd.channelNames.push_back(kNames[channels][c]);
        hd.channelTypeNames.push_back(hd.typeName);
    }
    // The colour space as OpenImageIO reported it: the sRGB chunk, else a
    // gAMA of 1 is linear, another gAMA gamma-corrected; neither, PNG's
    // default, sRGB.
    int intent = 0;
    double gamma = 0;
    const char* space = "sRGB";
    if (!png_get_sRGB(png, info, &intent) && png_get_gAMA(png, info, &gamma) && gamma > 0)
        space = std::abs(gamma - 1.0) < 1e-3 ? "Linear" : "GammaCorrected";
    hd.attributes.emplace_back("oiio:ColorSpace", space);
    png_textp text = nullptr;
    int count = 0;
    png_get_text(png, info, &text, &count);
    for (int i = 0; i < count; ++i) {
        std::string key = text[i].key, value(text[i].text, text[i].text_length);
        if (key == "oiio:ColorSpace") {  // the chunk above is the file's own word
            bool have = false;
            for (auto& a : hd.attributes) have = have || a.first == key;
            if (have) continue;
        }
        hd.attributes.emplace_back(std::move(key), std::move(value));
    }
    png_destroy_read_struct(&png, &info, nullptr);
    return true;
}

}  // namespace

bool isPng(const unsigned char* head, size_t size) { return size >= 8 && png_sig_cmp(head, 0, 8) == 0; }

void writePng(const std::filesystem::path& file, const BakedImage& img, const WriteOptions& options,
              const Metadata& metadata, const std::string& label) {
    if (img.channels < 1 || img.channels > 4 || (img.dtype != DType::UInt8 && img.dtype != DType::UInt16))
        throw Error(label, "PNG holds 1 to 4 channels of uint8 or uint16");
    // The texts as OpenImageIO wrote them: each metadata entry, then the
    // colour space; keys are PNG's Latin-1 keywords (1–79 bytes).
    Metadata all = metadata;
    if (!options.colorSpace.empty()) all.push_back({"oiio:ColorSpace", options.colorSpace});
    std::vector<png_text> texts;
    for (auto& [k, v] : all) {
        if (k.empty() || k.size() > 79) throw Error(label, "PNG metadata key \"" + k + "\" is not 1 to 79 bytes");
        png_text t{};
        t.compression = PNG_TEXT_COMPRESSION_NONE;
        t.key = const_cast<char*>(k.c_str());
        t.text = const_cast<char*>(v.c_str());
        t.text_length = v.size();
        texts.push_back(t);
    }
    WriteJob job{};
    job.img = &img;
    job.texts = texts.data();
    job.textCount = int(texts.size());
    job.hasTime = reproducibleTime(job.time);
    job.level = options.compression >= 0 ? std::min(options.compression, 9) : kDefaultPngLevel;
    job.colorSpace = options.colorSpace;
    job.file = std::fopen(file.string().c_str(), "wb");
    if (!job.file) throw Error(label, "cannot open for writing: " + std::string(std::strerror(errno)));
    PngErrors errors;
    const bool ok = writeRaw(job, errors);
    const bool closed = std::fclose(job.file) == 0;
    if (!ok) throw Error(label, std::string("write failed: ") + (*errors.message ? errors.message : "libpng error"));
    if (!closed) throw Error(label, "write failed: " + std::string(std::strerror(errno)));
}

PngFile::PngFile(const std::string& path, const std::string& where, const std::string& what)
    : path_(path), where_(where), what_(what) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (!f) throw Error(where, what + ": " + std::strerror(errno));
    int bytes = 0;
    ReadJob job{f, &header_, nullptr, &bytes};
    PngErrors errors;
    DecodeBuffers buffers;
    const bool ok = readRaw(job, errors, buffers);
    std::fclose(f);
    if (!ok) {
        header_ = ImageHeader{};
        throw Error(where, what + ": PNG read error: " + (*errors.message ? errors.message : "libpng error"));
    }
}

void PngFile::read(int channels, DType type, void* data) {
    if (pixels_.empty()) {
        // Decoded now, after the caller has seen the header (and refused an
        // image over its limits): the file again, this time all of it.
        std::FILE* f = std::fopen(path_.c_str(), "rb");
        if (!f) throw Error(where_, what_ + ": " + std::strerror(errno));
        ImageHeader unused;
        int bytes = 0;
        ReadJob job{f, &unused, &pixels_, &bytes};
        PngErrors errors;
        DecodeBuffers buffers;
        const bool ok = readRaw(job, errors, buffers);
        std::fclose(f);
        if (!ok || (bytes == 2) != (header_.dtype == DType::UInt16) ||
            pixels_.size() != size_t(header_.width) * header_.height * header_.channels * size_t(bytes)) {
            pixels_.clear();
            throw Error(where_, what_ + ": PNG read error: " +
                                    (!ok && *errors.message ? errors.message : "the file changed while it was read"));
        }
    }
    const size_t nc = size_t(header_.channels), pixels = size_t(header_.width) * header_.height;
    const size_t out = size_t(std::min(channels, header_.channels)), bytes = header_.dtype == DType::UInt16 ? 2 : 1;
    if (type == header_.dtype) {  // as stored (stitch): the first `out` samples of each pixel
        for (size_t p = 0; p < pixels; ++p)
            std::memcpy(static_cast<uint8_t*>(data) + p * out * bytes, pixels_.data() + p * nc * bytes, out * bytes);
        return;
    }
    if (type != DType::Float) throw Error(where_, what_ + ": internal: a PNG is read as float or as stored");
    // To float as OpenImageIO converts: v · (1/255), v · (1/65535).
    const auto toFloat = [&](auto sample, float scale) {
        float* dst = static_cast<float*>(data);
        for (size_t p = 0; p < pixels; ++p)
            for (size_t c = 0; c < out; ++c) dst[p * out + c] = float(sample(p * nc + c)) * scale;
    };
    const uint8_t* src = pixels_.data();
    if (bytes == 1) toFloat([src](size_t i) { return src[i]; }, 1.0f / 255.0f);
    else
        toFloat([src](size_t i) {
            uint16_t v;
            std::memcpy(&v, src + 2 * i, 2);
            return v;
        }, 1.0f / 65535.0f);
}

}  // namespace texbake::io
