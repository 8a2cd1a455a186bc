#include "texbake/bake.h"
#include "core/program.h"

#include <Imath/half.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <mutex>
#include <thread>

#include "texbake/error.h"
#include "core/random.h"
#include "io/formats.h"

namespace texbake {

namespace {

constexpr size_t kBatch = 256;

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

using io::dtypeBytes;

/// Converts one float to the output dtype D and stores it.
template <DType D>
inline void encodeAs(bool srgb, float v, uint8_t* dst) {
    if constexpr (D == DType::UInt8) {
        if (!(v == v)) v = 0;  // NaN
        if (srgb) v = srgbEncode(v);
        float q = std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f;
        *dst = uint8_t(q);
    } else if constexpr (D == DType::UInt16) {
        if (!(v == v)) v = 0;
        if (srgb) v = srgbEncode(v);
        uint16_t q = uint16_t(std::clamp(v, 0.0f, 1.0f) * 65535.0f + 0.5f);
        std::memcpy(dst, &q, 2);
    } else if constexpr (D == DType::Half) {
        if (srgb) v = srgbEncode(v);
        Imath::half h(v);
        uint16_t bits = h.bits();
        std::memcpy(dst, &bits, 2);
    } else {
        if (srgb) v = srgbEncode(v);
        std::memcpy(dst, &v, 4);
    }
}

/// One output's channels for a batch: where each comes from and how it is
/// stored (packed and layered outputs read several nodes' channels).
struct Gathered {
    const float* c[io::kMaxFileChannels];
    float bg[io::kMaxFileChannels];   ///< the background where the camera ray missed
    bool srgb[io::kMaxFileChannels];
    bool half[io::kMaxFileChannels];  ///< a half channel of a float file: rounded to half
    int count = 0;
};

/// Stores n consecutive pixels of one row: channel values from sample i0
/// on, the background where the camera ray missed.
template <DType D>
void encodeRun(const Gathered& out, size_t i0, size_t n, const uint8_t* hit, uint8_t* dst) {
    constexpr size_t bpv = dtypeBytes(D);
    for (size_t i = i0; i < i0 + n; ++i)
        for (int c = 0; c < out.count; ++c, dst += bpv) {
            const float v = hit[i] ? out.c[c][i] : out.bg[c];
            if constexpr (D == DType::Float) {
                if (out.half[c]) {  // the value the file's half channel will hold
                    encodeAs<D>(false, float(Imath::half(out.srgb[c] ? srgbEncode(v) : v)), dst);
                    continue;
                }
            }
            encodeAs<D>(out.srgb[c], v, dst);
        }
}

/// The range of n pixels' values about to be stored (the same values as
/// encodeRun's), for clipping warnings and --stats.
void accumulateRange(const Gathered& out, size_t i0, size_t n, const uint8_t* hit, ValueRange& r) {
    float lo = r.any ? r.lo : INFINITY, hi = r.any ? r.hi : -INFINITY;
    uint64_t below = 0, above = 0, bad = 0;
    for (int c = 0; c < out.count; ++c) {
        const float* x = out.c[c];
        const float bg = out.bg[c];
        float l = lo, h = hi;
        uint32_t b = 0, a = 0, nf = 0;
        for (size_t i = i0; i < i0 + n; ++i) {
            const float v = hit[i] ? x[i] : bg;
            const bool fin = v - v == 0.0f;  // false for NaN and ±inf
            l = fin && v < l ? v : l;
            h = fin && v > h ? v : h;
            b += fin & (v < 0.0f);
            a += fin & (v > 1.0f);
            nf += !fin;
        }
        lo = l;
        hi = h;
        below += b;
        above += a;
        bad += nf;
    }
    r.values += uint64_t(n) * out.count;
    r.below += below;
    r.above += above;
    r.nonFinite += bad;
    if (lo <= hi) {
        r.lo = lo;
        r.hi = hi;
        r.any = true;
    }
}

struct Tile {
    int x0, y0, x1, y1;
};

/// Per-thread state: reused across tiles, never shared.
struct alignas(64) Worker {  // its own cache lines: no false sharing between threads
    ProgramScratch scratch;
    SampleBatch batch;
    std::vector<double> rx, ry;
    std::vector<uint32_t> pixel;
    std::vector<double> sums;  ///< reference: per-pixel channel sums of a tile
    std::vector<ValueRange> ranges;  ///< per output
    double encodeSeconds = 0;
};

/// The raster positions and pixel indices of samples [start, start + n) of
/// tile t: pixel centres walking its rows, or (spp > 0, the reference) spp
/// jittered samples per pixel, one per stratum of an nx × ny grid. The
/// jitter hashes the pixel and the sample: no tile or thread shows.
void samplePositions(const Tile& t, size_t start, size_t n, int spp, int nx, int ny, int width, Worker& w) {
    const int tw = t.x1 - t.x0;
    w.rx.resize(n);
    w.ry.resize(n);
    w.pixel.resize(n);
    if (spp == 0) {
        int x = t.x0 + int(start % tw), y = t.y0 + int(start / tw);
        for (size_t i = 0; i < n; ++i) {
            w.pixel[i] = uint32_t(size_t(y) * width + x);
            w.rx[i] = x + 0.5;
            w.ry[i] = y + 0.5;
            if (++x == t.x1) {
                x = t.x0;
                ++y;
            }
        }
        return;
    }
    for (size_t i = 0; i < n; ++i) {
        size_t g = start + i, local = g / spp;
        int k = int(g % spp);
        int x = t.x0 + int(local % tw), y = t.y0 + int(local / tw);
        uint32_t pix = uint32_t(size_t(y) * width + x);
        w.pixel[i] = pix;
        uint32_t h = hash32(pix, uint32_t(k), 0x2efe2e9cU);
        w.rx[i] = x + (k % nx + double(unitFloat(h))) / nx;
        w.ry[i] = y + (k / nx + double(unitFloat(hash32(h)))) / ny;
    }
}

void stratumCounts(int spp, int& nx, int& ny) {
    // nx·ny = spp exactly, as square as possible (a prime spp gives strips).
    nx = int(std::sqrt(double(spp)));
    while (spp % nx) --nx;
    ny = spp / nx;
}

}  // namespace

float srgbEncode(float x) {
    if (!(x > 0.0031308f)) return x <= 0 ? (x == x ? 0.0f : x) : 12.92f * x;
    return 1.055f * std::pow(x, 1 / 2.4f) - 0.055f;
}

float srgbDecode(float x) {
    if (x <= 0.04045f) return x / 12.92f;
    return std::pow((x + 0.055f) / 1.055f, 2.4f);
}

void ValueRange::merge(const ValueRange& o) {
    if (o.any) {
        lo = any ? std::min(lo, o.lo) : o.lo;
        hi = any ? std::max(hi, o.hi) : o.hi;
        any = true;
    }
    values += o.values;
    below += o.below;
    above += o.above;
    nonFinite += o.nonFinite;
}

ValueRange rangeOf(const BakedImage& img) {
    ValueRange r;
    const size_t n = img.bytes.size() / std::max<size_t>(1, img.bytesPerValue());
    float lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; ++i) {
        const float v = img.valueAsFloat(i);
        if (!(v - v == 0.0f)) {
            ++r.nonFinite;
            continue;
        }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
        r.below += v < 0;
        r.above += v > 1;
    }
    r.values = n;
    if (lo <= hi) {
        r.lo = lo;
        r.hi = hi;
        r.any = true;
    }
    return r;
}

size_t BakedImage::bytesPerValue() const { return dtypeBytes(dtype); }

float BakedImage::valueAsFloat(size_t i) const {
    const uint8_t* p = bytes.data() + i * bytesPerValue();
    switch (dtype) {
        case DType::UInt8: return *p / 255.0f;
        case DType::UInt16: {
            uint16_t q;
            std::memcpy(&q, p, 2);
            return q / 65535.0f;
        }
        case DType::Half: {
            uint16_t bits;
            std::memcpy(&bits, p, 2);
            Imath::half h;
            h.setBits(bits);
            return float(h);
        }
        case DType::Float: {
            float f;
            std::memcpy(&f, p, 4);
            return f;
        }
    }
    return 0;
}

std::vector<BakedImage> bake(const CompiledGraph& g, const BakeOptions& opt, BakeStats* stats) {
    const Scene& scene = g.scene;
    int x0 = opt.x0, y0 = opt.y0, x1 = opt.x1, y1 = opt.y1;
    if (x0 == 0 && y0 == 0 && x1 == 0 && y1 == 0) {
        x1 = scene.width;
        y1 = scene.height;
    }
    if (x0 < 0 || y0 < 0 || x1 > scene.width || y1 > scene.height || x0 >= x1 || y0 >= y1)
        throw Error("--region", "the region must lie inside the " + std::to_string(scene.width) + "x" +
                                    std::to_string(scene.height) + " image and be non-empty");
    const int W = x1 - x0, H = y1 - y0;
    const int spp = opt.reference ? std::max(1, opt.spp) : 1;

    std::vector<BakedImage> images(g.outputs.size());
    // Per output, its channels' fixed parts: background, encoding, half rounding.
    std::vector<Gathered> layout(g.outputs.size());
    for (size_t o = 0; o < images.size(); ++o) {
        const OutputSpec& spec = g.outputs[o];
        BakedImage& img = images[o];
        img.width = W;
        img.height = H;
        img.channels = int(spec.channelMap.size());
        img.dtype = spec.dtype;
        img.compression = spec.compression;  // the writer's; render --compression overrides
        img.colorSpace = spec.srgb ? "sRGB" : "Linear";
        img.mipmap = spec.mipmap;
        img.wrap = spec.wrap;
        // Only a layer has a dtype of its own; the others are the output's.
        auto typeOf = [&](const OutputChannel& ch) {
            return spec.kind == OutputSpec::Kind::Layers ? ch.dtype : spec.dtype;
        };
        bool mixed = false;
        for (const OutputChannel& ch : spec.channelMap) {
            img.channelNames.push_back(ch.name);
            mixed = mixed || typeOf(ch) != spec.dtype;
        }
        Gathered& l = layout[o];
        l.count = img.channels;
        for (int c = 0; c < l.count; ++c) {
            const OutputChannel& ch = spec.channelMap[size_t(c)];
            if (mixed) img.channelTypes.push_back(typeOf(ch));
            l.bg[c] = g.background[ch.component];
            l.srgb[c] = spec.srgb && ch.name != "A";  // alpha is stored linear (PNG, TIFF, EXR)
            l.half[c] = typeOf(ch) == DType::Half && spec.dtype == DType::Float;
        }
        img.bytes.resize(size_t(W) * H * img.channels * img.bytesPerValue());
    }

    std::vector<Tile> tiles;
    const int ts = std::max(8, opt.tileSize);
    for (int ty = y0; ty < y1; ty += ts)
        for (int tx = x0; tx < x1; tx += ts) tiles.push_back({tx, ty, std::min(tx + ts, x1), std::min(ty + ts, y1)});

    int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min<int>(threads, int(tiles.size())));

    int nx = 1, ny = 1;
    stratumCounts(spp, nx, ny);

    // Writes n samples from sample i0 on, which lie on row y from column x
    // on, into output o.
    auto storeRun = [&](Worker& w, size_t o, const Gathered& out, size_t i0, size_t n, int x, int y,
                        const uint8_t* hit) {
        BakedImage& img = images[o];
        if (w.ranges.size() != images.size()) w.ranges.resize(images.size());
        if (io::isInteger(img.dtype))  // float files keep their values: rangeOf() after the bake
            accumulateRange(out, i0, n, hit, w.ranges[o]);
        uint8_t* dst = img.bytes.data() + ((size_t(y - y0) * W + (x - x0)) * img.channels) * img.bytesPerValue();
        switch (img.dtype) {
            case DType::UInt8: encodeRun<DType::UInt8>(out, i0, n, hit, dst); break;
            case DType::UInt16: encodeRun<DType::UInt16>(out, i0, n, hit, dst); break;
            case DType::Half: encodeRun<DType::Half>(out, i0, n, hit, dst); break;
            case DType::Float: encodeRun<DType::Float>(out, i0, n, hit, dst); break;
        }
    };
    // Where output o's channels are in this batch's results.
    auto gather = [&](const ProgramScratch& scratch, size_t o) {
        Gathered out = layout[o];
        for (int c = 0; c < out.count; ++c) {
            const OutputChannel& ch = g.outputs[o].channelMap[size_t(c)];
            out.c[c] = g.program->output(scratch, ch.root).c[ch.component];
        }
        return out;
    };
    size_t sumChannels = 0;  // reference: every output's channels, side by side
    std::vector<size_t> sumBase;
    for (auto& im : images) {
        sumBase.push_back(sumChannels);
        sumChannels += size_t(im.channels);
    }

    auto runTile = [&](Worker& w, const Tile& t) {
        const size_t tilePixels = size_t(t.x1 - t.x0) * (t.y1 - t.y0);
        const int tw = t.x1 - t.x0;
        const size_t total = tilePixels * spp;
        if (opt.reference) w.sums.assign(tilePixels * sumChannels, 0.0);
        for (size_t start = 0; start < total; start += kBatch) {
            size_t n = std::min(kBatch, total - start);
            samplePositions(t, start, n, opt.reference ? spp : 0, nx, ny, scene.width, w);
            scene.generate(w.rx.data(), w.ry.data(), w.pixel.data(), n, opt.reference ? 1.0 / std::sqrt(double(spp)) : 1.0,
                           w.batch);
            g.program->eval(w.batch, w.scratch);
            auto e0 = Clock::now();
            for (size_t o = 0; o < g.outputs.size(); ++o) {
                const Gathered out = gather(w.scratch, o);
                if (!opt.reference) {
                    int x = t.x0 + int(start % tw), y = t.y0 + int(start / tw);
                    for (size_t i = 0; i < n;) {
                        size_t run = std::min(n - i, size_t(t.x1 - x));
                        storeRun(w, o, out, i, run, x, y, w.batch.hit.data());
                        i += run;
                        x = t.x0;
                        ++y;
                    }
                } else {
                    for (size_t i = 0; i < n; ++i) {
                        size_t local = (start + i) / spp;
                        double* s = &w.sums[local * sumChannels + sumBase[o]];
                        for (int c = 0; c < out.count; ++c) s[c] += w.batch.hit[i] ? out.c[c][i] : out.bg[c];
                    }
                }
            }
            w.encodeSeconds += seconds(e0, Clock::now());
        }
        if (opt.reference) {
            auto e0 = Clock::now();
            float v[io::kMaxFileChannels];
            for (size_t local = 0; local < tilePixels; ++local) {
                int x = t.x0 + int(local % tw), y = t.y0 + int(local / tw);
                for (size_t o = 0; o < g.outputs.size(); ++o) {
                    Gathered one = layout[o];
                    for (int c = 0; c < one.count; ++c) {
                        v[c] = float(w.sums[local * sumChannels + sumBase[o] + size_t(c)] / spp);
                        one.c[c] = &v[c];
                    }
                    const uint8_t hit = 1;
                    storeRun(w, o, one, 0, 1, x, y, &hit);
                }
            }
            w.encodeSeconds += seconds(e0, Clock::now());
        }
    };

    std::atomic<size_t> next{0}, finished{0};
    std::vector<Worker> workers(threads);
    std::mutex errorMutex;
    std::exception_ptr error;
    auto loop = [&](int id) {
        try {
            for (size_t i; (i = next.fetch_add(1)) < tiles.size();) {
                runTile(workers[id], tiles[i]);
                size_t done = finished.fetch_add(1) + 1;
                if (opt.onTile) opt.onTile(done, tiles.size());
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(errorMutex);
            if (!error) error = std::current_exception();
            next = tiles.size();
        }
    };
    auto t0 = Clock::now();
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(loop, i);
    loop(0);
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
    if (stats) {
        stats->evalSeconds = seconds(t0, Clock::now());
        stats->encodeSeconds = 0;
        for (auto& w : workers) stats->encodeSeconds += w.encodeSeconds;
        stats->samples = uint64_t(W) * H * spp;
        stats->threads = threads;
        stats->ranges.assign(images.size(), ValueRange{});
        for (auto& w : workers)
            for (size_t o = 0; o < w.ranges.size(); ++o) stats->ranges[o].merge(w.ranges[o]);
    }
    return images;
}

}  // namespace texbake
