#include "image/mipmap.h"

#include <algorithm>
#include <cmath>

namespace texbake {

namespace {

constexpr int kWeightTableSize = 128;

/// pbrt's Gaussian EWA weights: exp(−α r²) − exp(−α), α = 2, for r² in [0, 1].
const float* weightTable() {
    static const std::vector<float> table = [] {
        std::vector<float> t(kWeightTableSize);
        const double alpha = 2;
        for (int i = 0; i < kWeightTableSize; ++i) {
            double r2 = double(i) / (kWeightTableSize - 1);
            t[i] = float(std::exp(-alpha * r2) - std::exp(-alpha));
        }
        return t;
    }();
    return table.data();
}

/// The weighted sum of EWA over runs of texels. Along a row r² is the
/// quadratic A·ss² + bq·ss + c of the texel's offset ss from the centre; it
/// is stepped by forward differences (exact enough in double: a row holds at
/// most a few hundred texels) instead of evaluated per texel.
struct EwaSum {
    float sum[4] = {0, 0, 0, 0}, wsum = 0;
    int visited = 0;
    template <int NC>
    void add(const float* v, int nc, int len, double ss, double A, double bq, double c, const float* ref,
             const float* table, int tableSize) {
        double r = (A * ss + bq) * ss + c, dr = A * (2 * ss + 1) + bq;
        const double ddr = 2 * A;
        const int n = NC > 0 ? NC : nc;
        for (int j = 0; j < len; ++j, v += n, r += dr, dr += ddr) {
            float r2 = float(r);
            if (!(r2 < 1)) continue;
            float wt = table[std::min(int(std::max(r2, 0.0f) * float(tableSize)), tableSize - 1)];
            for (int k = 0; k < n; ++k) sum[k] += wt * (v[k] - ref[k]);
            wsum += wt;
            ++visited;
        }
    }
};

/// One level down: each destination texel is the exact area average of the
/// source over its footprint. Weights are written as offsets from a reference
/// texel, so a constant image stays exactly constant.
ImageLevel downsample(const ImageLevel& src, int channels) {
    ImageLevel dst;
    dst.width = std::max(1, src.width / 2);
    dst.height = std::max(1, src.height / 2);
    dst.texels.assign(size_t(dst.width) * dst.height * channels, 0.0f);
    // Separable: the 1D coverage of source texels by each destination texel.
    auto weights = [](int n, int m) {
        std::vector<std::vector<std::pair<int, double>>> w(m);
        double ratio = double(n) / m;
        for (int i = 0; i < m; ++i) {
            double a = i * ratio, b = (i + 1) * ratio;
            for (int k = int(std::floor(a)); k < int(std::ceil(b)) && k < n; ++k) {
                double cover = std::min(b, double(k + 1)) - std::max(a, double(k));
                if (cover > 1e-12) w[i].push_back({k, cover / ratio});
            }
        }
        return w;
    };
    auto wx = weights(src.width, dst.width), wy = weights(src.height, dst.height);
    for (int y = 0; y < dst.height; ++y)
        for (int x = 0; x < dst.width; ++x)
            for (int c = 0; c < channels; ++c) {
                float ref = src.texels[(size_t(wy[y][0].first) * src.width + wx[x][0].first) * channels + c];
                double sum = 0;
                for (auto [sy, wyv] : wy[y])
                    for (auto [sx, wxv] : wx[x])
                        sum += wyv * wxv * (double(src.texels[(size_t(sy) * src.width + sx) * channels + c]) - ref);
                dst.texels[(size_t(y) * dst.width + x) * channels + c] = float(ref + sum);
            }
    return dst;
}

inline float lerp(float t, float a, float b) { return a + t * (b - a); }

}  // namespace

MipMap::MipMap(int width, int height, int channels, std::vector<float> level0) : channels_(channels) {
    ImageLevel l0;
    l0.width = width;
    l0.height = height;
    l0.texels = std::move(level0);
    levels_.push_back(std::move(l0));
    while (levels_.back().width > 1 || levels_.back().height > 1)
        levels_.push_back(downsample(levels_.back(), channels));
}

/// i modulo size, in [0, size); no division for the usual i already inside.
static inline int wrapRepeat(int i, int size) {
    if (unsigned(i) < unsigned(size)) return i;
    i %= size;
    return i < 0 ? i + size : i;
}

/// ⌊v⌋ and ⌈v⌉ for |v| < 2³¹ without a libm call (the library's baseline
/// x86-64 has no rounding instruction).
static inline int floorSmall(double v) {
    int i = int(v);
    return i - (v < i);
}
static inline int ceilSmall(double v) {
    int i = int(v);
    return i + (v > i);
}

void MipMap::texel(int level, int x, int y, Wrap wrap, float* out) const {
    const ImageLevel& l = levels_[level];
    switch (wrap) {
        case Wrap::Repeat:
            x = wrapRepeat(x, l.width);
            y = wrapRepeat(y, l.height);
            break;
        case Wrap::Clamp:
            x = std::clamp(x, 0, l.width - 1);
            y = std::clamp(y, 0, l.height - 1);
            break;
        case Wrap::Black:
            if (x < 0 || y < 0 || x >= l.width || y >= l.height) {
                for (int c = 0; c < channels_; ++c) out[c] = 0;
                return;
            }
            break;
    }
    const float* p = &l.texels[(size_t(y) * l.width + x) * channels_];
    for (int c = 0; c < channels_; ++c) out[c] = p[c];
}

/// Texel coordinates of (s, t) at a level: x right, y down from the top row.
static inline void toTexel(const ImageLevel& l, float s, float t, double& x, double& y) {
    x = double(s) * l.width;
    y = (1.0 - double(t)) * l.height;
}

/// floor() into an int, safe for any double (far coordinates only matter
/// modulo the image size, which repeat reduces again; clamp/black saturate).
static inline int floorToInt(double v, int size) {
    if (!std::isfinite(v)) return 0;
    double f = std::floor(v);
    if (f > 1e9 || f < -1e9) f = std::fmod(f, double(size)) + (f < 0 ? -2.0 * size : 2.0 * size);
    return int(f);
}

void MipMap::point(float s, float t, Wrap wrap, float* out) const {
    double x, y;
    toTexel(levels_[0], s, t, x, y);
    texel(0, floorToInt(x, levels_[0].width), floorToInt(y, levels_[0].height), wrap, out);
}

void MipMap::bilinear(int level, float s, float t, Wrap wrap, float* out) const {
    const ImageLevel& l = levels_[level];
    double x, y;
    toTexel(l, s, t, x, y);
    x -= 0.5;  // texel centres sit at +0.5
    y -= 0.5;
    int x0 = floorToInt(x, l.width), y0 = floorToInt(y, l.height);
    float fx = float(x - std::floor(x)), fy = float(y - std::floor(y));
    if (!(fx == fx)) fx = 0;
    if (!(fy == fy)) fy = 0;
    float a[4], b[4], c[4], d[4];
    texel(level, x0, y0, wrap, a);
    texel(level, x0 + 1, y0, wrap, b);
    texel(level, x0, y0 + 1, wrap, c);
    texel(level, x0 + 1, y0 + 1, wrap, d);
    // Nested lerps a + t(b − a): exact where the texels are equal.
    for (int k = 0; k < channels_; ++k) out[k] = lerp(fy, lerp(fx, a[k], b[k]), lerp(fx, c[k], d[k]));
}

void MipMap::trilinear(float s, float t, float width, Wrap wrap, float* out) const {
    // The level whose texel is `width` wide in (s, t) (pbrt-v3 after PR #275,
    // without the factor 2 that over-blurred). Huge widths: the coarsest level;
    // zero or NaN: the finest.
    const int top = levels() - 1;
    int maxDim = std::max(levels_[0].width, levels_[0].height);
    float lod = (width > 0) ? float(std::log2(double(width) * maxDim)) : 0.0f;
    if (!(lod > 0)) lod = 0;  // also NaN
    if (lod >= top) return bilinear(top, s, t, wrap, out);
    int i = int(std::floor(lod));
    float f = lod - i;
    float a[4], b[4];
    bilinear(i, s, t, wrap, a);
    bilinear(i + 1, s, t, wrap, b);
    for (int k = 0; k < channels_; ++k) out[k] = lerp(f, a[k], b[k]);
}

int MipMap::ewaLevel(int level, float s, float t, const float axis0[2], const float axis1[2], Wrap wrap,
                     float* out) const {
    const ImageLevel& l = levels_[level];
    double x, y;
    toTexel(l, s, t, x, y);
    // Far outside the image only the position modulo the size (repeat) or
    // the nearest border (clamp, black) matters: bring the centre near the
    // image so the texel loop's integers stay small.
    auto nearImage = [wrap](double v, int size) {
        if (!std::isfinite(v)) return 0.0;
        if (wrap == Wrap::Repeat) {
            if (v >= 0 && v < size) return v;  // the usual case: no fmod
            double m = std::fmod(v, double(size));
            return m < 0 ? m + size : m;
        }
        return std::clamp(v, -1e6, size + 1e6);
    };
    x = nearImage(x, l.width) - 0.5;
    y = nearImage(y, l.height) - 0.5;
    // pbrt's implicit ellipse A x² + B x y + C y² = F from the two axes, with
    // a one-texel blur (+1) so it always covers a texel.
    double A = double(axis0[1]) * axis0[1] + double(axis1[1]) * axis1[1] + 1;
    double B = -2 * (double(axis0[0]) * axis0[1] + double(axis1[0]) * axis1[1]);
    double C = double(axis0[0]) * axis0[0] + double(axis1[0]) * axis1[0] + 1;
    double invF = 1 / (A * C - B * B * 0.25);
    A *= invF;
    B *= invF;
    C *= invF;
    // The ellipse's vertical extent; per row, solve for the horizontal span,
    // so only texels inside are visited.
    double det = 4 * A * C - B * B;
    double tHalf = std::sqrt(4 * A / det);
    if (!(tHalf < 1e5)) {  // never for finite axes (A, C ≥ 1 before scaling); a guard for the int casts
        bilinear(level, s, t, wrap, out);
        return 0;
    }
    int t0 = ceilSmall(y - tHalf), t1 = floorSmall(y + tHalf);
    const float* table = weightTable();
    float ref[4];
    int refX = floorToInt(x + 0.5, l.width), refY = floorToInt(y + 0.5, l.height);
    texel(level, refX, refY, wrap, ref);
    const int nc = channels_, w = l.width, h = l.height;
    const double inv2A = 0.5 / A;
    EwaSum acc;
    auto wrapIndex = [wrap](int i, int size) {
        if (wrap == Wrap::Repeat) return wrapRepeat(i, size);
        return std::clamp(i, 0, size - 1);  // clamp; black is handled by the caller
    };
    for (int it = t0; it <= t1; ++it) {
        if (wrap == Wrap::Black && (it < 0 || it >= h)) continue;
        double tt = it - y;
        double bq = B * tt, cq = C * tt * tt - 1;
        double disc = bq * bq - 4 * A * cq;
        if (disc < 0) continue;
        double root = std::sqrt(disc);
        int s0 = ceilSmall(x + (-bq - root) * inv2A), s1 = floorSmall(x + (-bq + root) * inv2A);
        if (wrap == Wrap::Black) {
            s0 = std::max(s0, 0);
            s1 = std::min(s1, w - 1);
        }
        const float* row = &l.texels[size_t(wrapIndex(it, h)) * w * nc];
        // The row in runs of consecutive texels: one run inside the image,
        // more where it wraps (repeat) or leaves it (clamp: one texel each).
        const double cRow = C * tt * tt;
        for (int is = s0; is <= s1;) {
            int xi = wrapIndex(is, w), len;
            if (wrap == Wrap::Repeat) len = std::min(s1 - is + 1, w - xi);
            else if (is < 0 || is >= w) len = 1;
            else len = std::min(s1, w - 1) - is + 1;
            const float* first = row + size_t(xi) * nc;
            if (nc == 3) acc.add<3>(first, nc, len, is - x, A, bq, cRow, ref, table, kWeightTableSize);
            else if (nc == 1) acc.add<1>(first, nc, len, is - x, A, bq, cRow, ref, table, kWeightTableSize);
            else acc.add<0>(first, nc, len, is - x, A, bq, cRow, ref, table, kWeightTableSize);
            is += len;
        }
    }
    float sum[4] = {acc.sum[0], acc.sum[1], acc.sum[2], acc.sum[3]}, wsum = acc.wsum;
    int visited = acc.visited;
    if (!(wsum > 0)) {
        bilinear(level, s, t, wrap, out);
        return visited;
    }
    for (int k = 0; k < channels_; ++k) out[k] = ref[k] + sum[k] / wsum;
    return visited;
}

void MipMap::ewa(float s, float t, float dsdx, float dtdx, float dsdy, float dtdy, float maxAniso, Wrap wrap,
                 float* out) const {
    const int top = levels() - 1;
    float d[4] = {dsdx, dtdx, dsdy, dtdy};
    for (float& v : d) {
        if (v != v) return bilinear(0, s, t, wrap, out);  // NaN: no footprint known, read the point
        if (std::isinf(v)) return bilinear(top, s, t, wrap, out);
    }
    // The footprint's true axes: the singular vectors of J = [(dsdx, dtdx) (dsdy, dtdy)],
    // from the eigen-decomposition of M = J Jᵀ. (pbrt takes the shorter of the
    // two differentials as the minor axis, which over-blurs by levels when
    // they are nearly parallel.)
    double m00 = double(dsdx) * dsdx + double(dsdy) * dsdy;
    double m01 = double(dsdx) * dtdx + double(dsdy) * dtdy;
    double m11 = double(dtdx) * dtdx + double(dtdy) * dtdy;
    double tr = m00 + m11, diff = m00 - m11;
    double root = std::sqrt(diff * diff + 4 * m01 * m01);
    double l1 = 0.5 * (tr + root), l2 = std::max(0.0, 0.5 * (tr - root));
    double major = std::sqrt(l1), minor = std::sqrt(l2);
    if (!(major > 0)) return bilinear(0, s, t, wrap, out);  // a point
    // Major axis direction: the eigenvector of l1, (m01, l1 − m00); when that
    // vanishes (M diagonal) the larger diagonal entry's axis.
    double ex = m01, ey = l1 - m00;
    if (std::abs(ex) + std::abs(ey) < 1e-300 * (1 + l1)) {
        ex = m00 >= m11 ? 1 : 0;
        ey = m00 >= m11 ? 0 : 1;
    }
    double big = std::max(std::abs(ex), std::abs(ey));  // scaled so the squares cannot under- or overflow
    ex /= big;
    ey /= big;
    double el = std::sqrt(ex * ex + ey * ey);
    ex /= el;
    ey /= el;
    // Clamp the eccentricity: widen the minor axis to major / maxAnisotropy.
    if (minor * maxAniso < major) minor = major / maxAniso;
    // Level from the minor axis (in texels of level 0's larger side).
    int maxDim = std::max(levels_[0].width, levels_[0].height);
    double lod = std::log2(minor * maxDim);
    if (!(lod > 0)) lod = 0;
    if (lod >= top) return bilinear(top, s, t, wrap, out);  // beyond the pyramid: its top
    int i = int(std::floor(lod));
    float f = float(lod - i);
    float a[4], b[4];
    for (int k = 0; k < 2; ++k) {
        const ImageLevel& l = levels_[i + k];
        // Axes in this level's texel units; y runs down, so t flips.
        float axis0[2] = {float(major * ex * l.width), float(-major * ey * l.height)};
        float axis1[2] = {float(-minor * ey * l.width), float(-minor * ex * l.height)};
        ewaLevel(i + k, s, t, axis0, axis1, wrap, k == 0 ? a : b);
    }
    for (int k = 0; k < channels_; ++k) out[k] = lerp(f, a[k], b[k]);
}

}  // namespace texbake
