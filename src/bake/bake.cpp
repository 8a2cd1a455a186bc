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
#include "core/clock.h"
#include "core/coverage.h"
#include "core/random.h"
#include "bake/encode.h"
#include "bake/store.h"
#include "core/isa.h"
#include "core/text_formats.h"
#include "io/formats.h"

namespace texbake {

namespace {

/// Samples per batch (a quarter of a 64×64 tile); docs/performance.md,
/// "Choices measured in the code", has the measurement against 256.
constexpr size_t kBatch = 1024;


using io::dtypeBytes;

/// A tile of the bake's window (pixels, x1 and y1 exclusive).
using Tile = PixelRect;

/// The samples of `in` whose camera ray hit the surface, in order, into
/// `out`; false (and `out` untouched) when every one hit. A missed pixel
/// gets the background whatever the nodes give there, so they are not
/// evaluated: every node's value at a sample depends on that sample alone
/// (as tiles, regions and threads already require), so the hits' values are
/// the same bits either way. Only the arrays of `fields` are copied (the
/// program's reads): the others in `out` keep whatever they held.
bool compactHits(const SampleBatch& in, SampleBatch& out, std::vector<uint32_t>& index, unsigned fields) {
    size_t count = 0;
    for (size_t i = 0; i < in.n; ++i) count += in.hit[i];
    if (count == in.n) return false;  // the usual case, in one pass that vectorises
    index.resize(in.n);
    for (size_t i = 0, k = 0; i < in.n; ++i) {
        index[k] = uint32_t(i);
        k += in.hit[i];
    }
    out.resize(count);
    const uint32_t* at = index.data();
    forEachArray(
        in, out, [&](const auto& from, auto& to) {
            for (size_t k = 0; k < count; ++k) to[k] = from[at[k]];
        },
        fields);
    return true;
}

/// Per-thread state: reused across tiles, never shared.
struct alignas(64) Worker {  // its own cache lines: no false sharing between threads
    ProgramScratch scratch;
    SampleBatch batch;
    std::vector<double> rx, ry;
    std::vector<uint32_t> pixel;
    std::vector<float> coverage;  ///< each pixel's share on the surface (the plane's horizon crosses some)
    size_t across = 0;            ///< how many pixels of the batch the horizon crosses
    std::vector<float> blended[io::kMaxFileChannels];  ///< a batch's values blended with the background by coverage
    SampleBatch hits;                  ///< the batch's samples whose ray hit the surface, when some missed
    std::vector<uint32_t> hitIndex;    ///< where each of `hits` is in `batch`
    bool compacted = false;            ///< the program ran on `hits`, not on `batch`
    std::vector<float> expanded[io::kMaxFileChannels];  ///< an output's values back at the batch's positions
    std::vector<double> sums;  ///< reference: per-pixel channel sums of a tile
    std::vector<ValueRange> ranges;  ///< per output
    double encodeSeconds = 0;
    double geometrySeconds = 0;
};

/// The raster positions and pixel indices of samples [start, start + n) of
/// tile t: pixel centres walking its rows, or (spp > 0, the reference) spp
/// jittered samples per pixel, one per stratum of an nx × ny grid. The
/// jitter hashes the pixel and the sample: no tile or thread shows.
void samplePositions(const Tile& t, size_t start, size_t n, int spp, int nx, int ny, int width, Worker& w) {
    const int tw = t.width();
    w.rx.resize(n);
    w.ry.resize(n);
    w.pixel.resize(n);
    if (spp == 0) {
        // Pixel centres, a row's run at a time (plain loops that vectorise).
        int x = t.x0 + int(start % tw), y = t.y0 + int(start / tw);
        uint32_t* __restrict pixel = w.pixel.data();
        double *__restrict rx = w.rx.data(), *__restrict ry = w.ry.data();
        for (size_t i = 0; i < n; x = t.x0, ++y) {
            const size_t run = std::min(n - i, size_t(t.x1 - x));
            const uint32_t first = uint32_t(size_t(y) * width + x);
            const double cy = y + 0.5;
            for (size_t k = 0; k < run; ++k) {
                pixel[i + k] = first + uint32_t(k);
                rx[i + k] = double(x + int(k)) + 0.5;
                ry[i + k] = cy;
            }
            i += run;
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

namespace {

/// The window [x0, x1) × [y0, y1) a bake covers: the options' region or the
/// whole image.
using Window = PixelRect;

Window windowOf(const Scene& scene, const BakeOptions& opt) {
    Window w{opt.x0, opt.y0, opt.x1, opt.y1};
    if (w.x0 == 0 && w.y0 == 0 && w.x1 == 0 && w.y1 == 0) w = {0, 0, scene.width, scene.height};
    if (w.x0 < 0 || w.y0 < 0 || w.x1 > scene.width || w.y1 > scene.height || w.x0 >= w.x1 || w.y0 >= w.y1)
        throw Error(option("region"), "the region must lie inside the " + std::to_string(scene.width) + "x" +
                                    std::to_string(scene.height) + " image and be non-empty");
    return w;
}

/// Sizes each output's image and fills its channels' fixed parts (background,
/// encoding, half rounding) into `layout`.
void prepareImages(const CompiledGraph& g, const Window& win, std::vector<BakedImage>& images,
                   std::vector<Gathered>& layout) {
    images.assign(g.outputs.size(), BakedImage{});
    layout.assign(g.outputs.size(), Gathered{});
    for (size_t o = 0; o < images.size(); ++o) {
        const OutputSpec& spec = g.outputs[o];
        BakedImage& img = images[o];
        img.width = win.width();
        img.height = win.height();
        img.channels = int(spec.channelMap.size());
        img.dtype = spec.dtype;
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
            // No background for a coverage channel, nor for an output with
            // alpha (a swatch on no background): 0 off the surface.
            l.bg[c] = ch.coverage || spec.alpha >= 0 ? 0.0f : g.background[ch.component];
            l.srgb[c] = spec.srgb && ch.name != "A" && !ch.coverage;  // alpha is stored linear (PNG, TIFF, EXR)
            l.half[c] = typeOf(ch) == DType::Half && spec.dtype == DType::Float;
        }
        img.bytes.resize(size_t(img.width) * img.height * img.channels * img.bytesPerValue());
    }
}

/// The bake's tiles, in the order they are handed out, each of about
/// tileSize² pixels. `bands`: the window's width across and
/// ⌊tileSize²/width⌋ rows (at least one), so each output row is written in
/// one run per tile; else tileSize squares.
std::vector<Tile> tilesOf(const Window& win, int tileSize, bool bands) {
    std::vector<Tile> tiles;
    const int ts = std::max(8, tileSize);
    const int tw = bands ? win.width() : ts;
    const int th = bands ? std::max(1, ts * ts / tw) : ts;
    for (int ty = win.y0; ty < win.y1; ty += th)
        for (int tx = win.x0; tx < win.x1; tx += tw)
            tiles.push_back({tx, ty, std::min(tx + tw, win.x1), std::min(ty + th, win.y1)});
    return tiles;
}

/// Evaluates tiles in batches and stores them into the images: pixel
/// centres encoded as each batch finishes, or (the reference) spp samples
/// per pixel summed per tile, then their means encoded.
class TileBaker {
  public:
    TileBaker(const CompiledGraph& g, const BakeOptions& opt, const Window& win, std::vector<BakedImage>& images,
              const std::vector<Gathered>& layout)
        : g_(g), opt_(opt), win_(win), images_(images), layout_(layout),
          spp_(opt.reference ? std::max(1, opt.spp) : 1), poison_(poisonUnreadFieldsOn()) {
        stratumCounts(spp_, nx_, ny_);
        for (auto& im : images_) {  // reference: every output's channels, side by side
            sumBase_.push_back(sumChannels_);
            sumChannels_ += size_t(im.channels);
        }
    }
    int spp() const { return spp_; }

    void run(Worker& w, const Tile& t) const {
        const size_t tilePixels = size_t(t.width()) * t.height();
        const size_t total = tilePixels * spp_;
        if (opt_.reference) w.sums.assign(tilePixels * sumChannels_, 0.0);
        const double footprint = opt_.reference ? 1.0 / std::sqrt(double(spp_)) : 1.0;
        for (size_t start = 0; start < total; start += kBatch) {
            const size_t n = std::min(kBatch, total - start);
            const auto g0 = Clock::now();
            samplePositions(t, start, n, opt_.reference ? spp_ : 0, nx_, ny_, g_.scene.width, w);
            // Coverage for pixel centres only: the reference's point samples
            // hit or miss.
            w.coverage.resize(n);
            // Only the fields the program reads (or, checking that, all and
            // the others poisoned).
            const unsigned reads = g_.program->reads();
            w.across = g_.scene.generate(w.rx.data(), w.ry.data(), w.pixel.data(), n, footprint, w.batch,
                                         opt_.reference ? nullptr : w.coverage.data(), poison_ ? kAllFields : reads);
            if (poison_) poisonUnreadFields(w.batch, reads);
            w.geometrySeconds += secondsBetween(g0, Clock::now());
            w.compacted = compactHits(w.batch, w.hits, w.hitIndex, poison_ ? kAllFields : reads);
            if (!w.compacted) g_.program->eval(w.batch, w.scratch);
            else if (w.hits.n > 0) g_.program->eval(w.hits, w.scratch);
            const auto e0 = Clock::now();
            for (size_t o = 0; o < g_.outputs.size(); ++o) {
                if (opt_.reference) accumulate(w, o, start, n);
                else storeBatch(w, o, t, start, n);
            }
            w.encodeSeconds += secondsBetween(e0, Clock::now());
        }
        if (opt_.reference) storeMeans(w, t);
    }

  private:
    /// Where output o's channels are in this batch's results (n samples):
    /// the program's arrays, or, where it ran on the hits only, its values
    /// put back at their samples' positions (0 at the misses, which the
    /// stores replace by the background).
    Gathered gather(Worker& w, size_t o, size_t n) const {
        Gathered out = layout_[o];
        for (int c = 0; c < out.count; ++c) {
            if (w.compacted && w.hits.n == 0) {  // every ray missed: nothing ran
                w.expanded[c].assign(n, 0.0f);
                out.c[c] = w.expanded[c].data();
                continue;
            }
            const OutputChannel& ch = g_.outputs[o].channelMap[size_t(c)];
            const float* v = g_.program->output(w.scratch, ch.root).c[ch.component];
            if (w.compacted) {
                std::vector<float>& e = w.expanded[c];
                e.resize(n);
                const uint8_t* hit = w.batch.hit.data();
                for (size_t i = 0, k = 0; i < n; ++i) {
                    e[i] = hit[i] ? v[k] : 0.0f;
                    k += hit[i];
                }
                v = e.data();
            }
            out.c[c] = v;
        }
        return out;
    }

    /// Writes n samples from sample i0 on, which lie on row y from column x
    /// on, into output o.
    void storeRun(Worker& w, size_t o, const Gathered& out, size_t i0, size_t n, int x, int y,
                  const uint8_t* hit) const {
        BakedImage& img = images_[o];
        if (w.ranges.size() != images_.size()) w.ranges.resize(images_.size());
        if (io::isInteger(img.dtype))  // float files keep their values: rangeOf() after the bake
            accumulateRange(out, i0, n, hit, w.ranges[o]);
        uint8_t* dst = img.bytes.data() +
                       ((size_t(y - win_.y0) * win_.width() + (x - win_.x0)) * img.channels) * img.bytesPerValue();
        encodeRun(img.dtype, out, i0, n, hit, dst);
    }

    /// One batch of pixel centres into output o, row run by row run; a pixel
    /// the plane's horizon crosses is its value and the background in the
    /// shares of its area (the values blended in linear, before encoding).
    void storeBatch(Worker& w, size_t o, const Tile& t, size_t start, size_t n) const {
        Gathered out = gather(w, o, n);
        const uint8_t* hit = w.batch.hit.data();
        const float* cov = w.coverage.data();
        const OutputSpec& spec = g_.outputs[o];
        if (w.across)
            for (int c = 0; c < out.count; ++c) {
                // A coverage channel holds the shares already; an output
                // with alpha keeps its colour (unassociated) or takes it
                // times the share (associated); the others blend with the
                // background.
                if (spec.channelMap[size_t(c)].coverage || (spec.alpha >= 0 && spec.unassociatedAlpha)) continue;
                std::vector<float>& v = w.blended[c];
                v.assign(out.c[c], out.c[c] + n);
                const float bg = out.bg[c];
                for (size_t i = 0; i < n; ++i)
                    if (hit[i]) v[i] = blend(bg, v[i], cov[i]);
                out.c[c] = v.data();
            }
        const int tw = t.width();
        int x = t.x0 + int(start % tw), y = t.y0 + int(start / tw);
        for (size_t i = 0; i < n;) {
            const size_t run = std::min(n - i, size_t(t.x1 - x));
            storeRun(w, o, out, i, run, x, y, w.batch.hit.data());
            i += run;
            x = t.x0;
            ++y;
        }
    }

    /// The reference: one batch's samples added to their pixels' sums.
    void accumulate(Worker& w, size_t o, size_t start, size_t n) const {
        const Gathered out = gather(w, o, n);
        for (size_t i = 0; i < n; ++i) {
            const size_t local = (start + i) / spp_;
            double* s = &w.sums[local * sumChannels_ + sumBase_[o]];
            for (int c = 0; c < out.count; ++c) s[c] += w.batch.hit[i] ? out.c[c][i] : out.bg[c];
        }
    }

    /// The reference: every pixel's mean of a finished tile, encoded.
    void storeMeans(Worker& w, const Tile& t) const {
        const auto e0 = Clock::now();
        const size_t tilePixels = size_t(t.width()) * t.height();
        const int tw = t.width();
        float v[io::kMaxFileChannels];
        for (size_t local = 0; local < tilePixels; ++local) {
            const int x = t.x0 + int(local % tw), y = t.y0 + int(local / tw);
            for (size_t o = 0; o < g_.outputs.size(); ++o) {
                Gathered one = layout_[o];
                for (int c = 0; c < one.count; ++c) {
                    v[c] = float(w.sums[local * sumChannels_ + sumBase_[o] + size_t(c)] / spp_);
                    one.c[c] = &v[c];
                }
                // Unassociated alpha: the mean colour of the samples on the
                // surface (the sums are of colour × hit, associated).
                const OutputSpec& spec = g_.outputs[o];
                if (spec.alpha >= 0 && spec.unassociatedAlpha) {
                    const float a = v[spec.alpha];
                    for (int c = 0; c < one.count; ++c)
                        if (c != spec.alpha) v[c] = a > 0 ? v[c] / a : 0.0f;
                }
                const uint8_t hit = 1;
                storeRun(w, o, one, 0, 1, x, y, &hit);
            }
        }
        w.encodeSeconds += secondsBetween(e0, Clock::now());
    }

    const CompiledGraph& g_;
    const BakeOptions& opt_;
    const Window win_;
    std::vector<BakedImage>& images_;
    const std::vector<Gathered>& layout_;
    const int spp_;
    const bool poison_;  ///< poisonUnreadFieldsOn() when the bake began
    int nx_ = 1, ny_ = 1;
    size_t sumChannels_ = 0;
    std::vector<size_t> sumBase_;
};

/// Runs every tile on `workers.size()` threads (this one included), tiles
/// handed out in order; the first exception stops the rest and is rethrown.
void runTiles(const std::vector<Tile>& tiles, std::vector<Worker>& workers, const TileBaker& baker,
              const std::function<void(size_t, size_t)>& onTile) {
    std::atomic<size_t> next{0}, finished{0};
    std::mutex errorMutex;
    std::exception_ptr error;
    auto loop = [&](size_t id) {
        try {
            for (size_t i; (i = next.fetch_add(1)) < tiles.size();) {
                baker.run(workers[id], tiles[i]);
                const size_t done = finished.fetch_add(1) + 1;
                if (onTile) onTile(done, tiles.size());
            }
        } catch (...) {
            std::lock_guard<std::mutex> lock(errorMutex);
            if (!error) error = std::current_exception();
            next = tiles.size();
        }
    };
    std::vector<std::thread> pool;
    for (size_t i = 1; i < workers.size(); ++i) pool.emplace_back(loop, i);
    loop(0);
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

}  // namespace

std::vector<BakedImage> bake(const CompiledGraph& g, const BakeOptions& opt, BakeStats* stats) {
    isa::chosen();  // a bad TEXBAKE_ISA is an Error here, not in a worker thread
    const Window win = windowOf(g.scene, opt);
    std::vector<BakedImage> images;
    std::vector<Gathered> layout;
    prepareImages(g, win, images, layout);
    // The plane in bands (squares stored slower: docs/performance.md,
    // "Choices measured in the code"). The sphere and
    // cylinder in squares: most lie wholly on or off the surface, where a
    // band crosses the silhouette in every row and compactHits copies nearly
    // every batch (their bakes 10–20% slower in bands).
    const std::vector<Tile> tiles = tilesOf(win, opt.tileSize, g.scene.surface.shape == Shape::Plane);
    int threads = opt.threads > 0 ? opt.threads : int(std::max(1u, std::thread::hardware_concurrency()));
    threads = std::max(1, std::min<int>(threads, int(tiles.size())));
    const TileBaker baker(g, opt, win, images, layout);
    std::vector<Worker> workers(static_cast<size_t>(threads));
    for (Worker& w : workers) w.scratch.timed = stats != nullptr;
    const auto t0 = Clock::now();
    runTiles(tiles, workers, baker, opt.onTile);
    if (stats) {
        stats->evalSeconds = secondsBetween(t0, Clock::now());
        stats->encodeSeconds = 0;
        stats->geometrySeconds = 0;
        for (auto& w : workers) {
            stats->encodeSeconds += w.encodeSeconds;
            stats->geometrySeconds += w.geometrySeconds;
        }
        stats->nodeSeconds.clear();
        for (size_t i = 0; i < g.program->stepCount(); ++i) {
            if (g.program->step(i).node->isConstant()) continue;  // filled once, not per batch
            double sum = 0;
            for (auto& w : workers) sum += i < w.scratch.stepSeconds.size() ? w.scratch.stepSeconds[i] : 0.0;
            stats->nodeSeconds.emplace_back(g.program->step(i).pointer, sum);
        }
        stats->octaves.clear();
        for (size_t i = 0; i < g.program->stepCount(); ++i) {
            OctaveTally t;
            for (auto& w : workers)
                for (const OctaveTally& o : w.scratch.octaves)
                    if (o.node == g.program->step(i).node.get()) {
                        t.node = o.node;
                        t.asked = o.asked;
                        t.merge(o);
                    }
            if (t.samples)
                stats->octaves.push_back({g.program->step(i).pointer, t.asked, t.min, t.sum / double(t.samples), t.max});
        }
        stats->samples = uint64_t(win.width()) * win.height() * baker.spp();
        stats->threads = threads;
        stats->ranges.assign(images.size(), ValueRange{});
        for (auto& w : workers)
            for (size_t o = 0; o < w.ranges.size(); ++o) stats->ranges[o].merge(w.ranges[o]);
    }
    return images;
}

}  // namespace texbake
