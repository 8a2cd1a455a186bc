#include "image/mipmap.h"

#include "image/ewa.h"

#include <algorithm>
#include <cmath>

namespace texbake {

namespace {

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
    while ((1LL << pbrtTop_) < std::max(width, height)) ++pbrtTop_;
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
    if (v > -1e9 && v < 1e9) return floorSmall(v);  // the usual case, without a libm call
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

/// The four texels around (s, t) at a level and the position between them.
struct BilinearCell {
    float a[4], b[4], c[4], d[4];  ///< (x0, y0), (x0 + 1, y0), (x0, y0 + 1), (x0 + 1, y0 + 1)
    float fx, fy;
};

void MipMap::bilinearCell(int level, float s, float t, Wrap wrap, BilinearCell& q) const {
    const ImageLevel& l = levels_[level];
    double x, y;
    toTexel(l, s, t, x, y);
    x -= 0.5;  // texel centres sit at +0.5
    y -= 0.5;
    int x0 = floorToInt(x, l.width), y0 = floorToInt(y, l.height);
    q.fx = float(x - std::floor(x));
    q.fy = float(y - std::floor(y));
    if (!(q.fx == q.fx)) q.fx = 0;
    if (!(q.fy == q.fy)) q.fy = 0;
    texel(level, x0, y0, wrap, q.a);
    texel(level, x0 + 1, y0, wrap, q.b);
    texel(level, x0, y0 + 1, wrap, q.c);
    texel(level, x0 + 1, y0 + 1, wrap, q.d);
}

void MipMap::bilinear(int level, float s, float t, Wrap wrap, float* out) const {
    BilinearCell q;
    bilinearCell(level, s, t, wrap, q);
    // Nested lerps a + t(b − a): exact where the texels are equal.
    for (int k = 0; k < channels_; ++k) out[k] = lerp(q.fy, lerp(q.fx, q.a[k], q.b[k]), lerp(q.fx, q.c[k], q.d[k]));
}

void MipMap::bilinearGradient(int level, float s, float t, Wrap wrap, float* out, float* dds, float* ddt) const {
    BilinearCell q;
    bilinearCell(level, s, t, wrap, q);
    const float fx = q.fx, fy = q.fy, w = float(levels_[level].width), h = float(levels_[level].height);
    // x = s·width, y = (1 − t)·height: ∂x/∂s = width, ∂y/∂t = −height.
    for (int k = 0; k < channels_; ++k) {
        out[k] = lerp(fy, lerp(fx, q.a[k], q.b[k]), lerp(fx, q.c[k], q.d[k]));  // bilinear()'s value, to the bit
        dds[k] = w * ((1 - fy) * (q.b[k] - q.a[k]) + fy * (q.d[k] - q.c[k]));
        ddt[k] = -h * ((1 - fx) * (q.c[k] - q.a[k]) + fx * (q.d[k] - q.b[k]));
    }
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

void MipMap::pointAt(int level, float s, float t, Wrap wrap, float* out) const {
    double x, y;
    toTexel(levels_[level], s, t, x, y);
    texel(level, floorToInt(x, levels_[level].width), floorToInt(y, levels_[level].height), wrap, out);
}

void MipMap::pbrtLevel(int kind, bool v3, float s, float t, float maxDeriv, Wrap wrap, float* out) const {
    const int top = levels() - 1;
    const double width = 2.0 * double(maxDeriv);
    double level = width > 0 ? pbrtTop_ + std::log2(std::max(width, 1e-8)) : -1.0;  // 0 and NaN: the finest
    if (level >= top) return texel(top, 0, 0, wrap, out);
    const int i = level > 0 ? int(std::floor(level)) : 0;
    if (kind == 0) return pointAt(i, s, t, wrap, out);
    if (kind == 1 || (kind == 2 && !v3 && i == 0) || (kind == 2 && v3 && level < 0)) return bilinear(i, s, t, wrap, out);
    const float f = float(level - i);
    float a[4], b[4];
    bilinear(i, s, t, wrap, a);
    bilinear(i + 1, s, t, wrap, b);
    for (int k = 0; k < channels_; ++k) out[k] = lerp(f, a[k], b[k]);
}

namespace {

/// pbrt's implicit ellipse A x² + B x y + C y² = F from one level's two axes
/// (texels), with a one-texel blur (+1) so it always covers a texel, scaled
/// to F = 1; and its vertical extent (per row the job solves for the
/// horizontal span, so only texels inside are visited). Straight-line code,
/// so ewaBatch's loop over a batch vectorises.
inline EwaEllipse ewaEllipse(const float axis0[2], const float axis1[2]) {
    double A = double(axis0[1]) * axis0[1] + double(axis1[1]) * axis1[1] + 1;
    double B = -2 * (double(axis0[0]) * axis0[1] + double(axis1[0]) * axis1[1]);
    double C = double(axis0[0]) * axis0[0] + double(axis1[0]) * axis1[0] + 1;
    const double invF = 1 / (A * C - B * B * 0.25);
    A *= invF;
    B *= invF;
    C *= invF;
    const double det = 4 * A * C - B * B;
    return {A, B, C, 0.5 / A, std::sqrt(4 * A / det)};
}

}  // namespace

bool MipMap::ewaJob(int level, float s, float t, const float axis0[2], const float axis1[2], Wrap wrap,
                    EwaJob& job) const {
    return ewaJobFrom(ewaEllipse(axis0, axis1), level, s, t, wrap, job);
}

bool MipMap::ewaJobFrom(const EwaEllipse& e, int level, float s, float t, Wrap wrap, EwaJob& job) const {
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
    const double A = e.A, B = e.B, C = e.C, tHalf = e.tHalf;
    if (!(tHalf < 1e5)) return false;  // never for finite axes (A, C ≥ 1 before scaling); a guard for the int casts
    job.texels = l.texels.data();
    job.w = l.width;
    job.h = l.height;
    job.nc = channels_;
    job.wrap = wrap;
    job.x = x;
    job.y = y;
    job.A = A;
    job.B = B;
    job.C = C;
    job.inv2A = e.inv2A;
    job.t0 = ceilSmall(y - tHalf);
    job.t1 = floorSmall(y + tHalf);
    texel(level, floorToInt(x + 0.5, l.width), floorToInt(y + 0.5, l.height), wrap, job.ref);
    return true;
}

void MipMap::ewaEllipseBatch(const EwaPlan* __restrict plans, size_t n, EwaEllipse* __restrict out) {
    for (int k = 0; k < 2; ++k)
        for (size_t i = 0; i < n; ++i) out[k * n + i] = ewaEllipse(plans[i].axis0[k], plans[i].axis1[k]);
}

void MipMap::ewaFinish(int level, float s, float t, Wrap wrap, const EwaJob& job, const EwaResult& r,
                       float* out) const {
    if (!(r.wsum > 0)) return bilinear(level, s, t, wrap, out);
    for (int k = 0; k < channels_; ++k) out[k] = job.ref[k] + r.sum[k] / r.wsum;
}

int MipMap::ewaLevel(int level, float s, float t, const float axis0[2], const float axis1[2], Wrap wrap,
                     float* out) const {
    EwaJob job;
    if (!ewaJob(level, s, t, axis0, axis1, wrap, job)) {
        bilinear(level, s, t, wrap, out);
        return 0;
    }
    EwaResult r;
    ewaRunScalar(job, r);
    ewaFinish(level, s, t, wrap, job, r, out);
    return r.visited;
}

namespace {

/// The singular vectors of the footprint's J = [(dsdx, dtdx) (dsdy, dtdy)],
/// from the eigen-decomposition of M = J Jᵀ (pbrt takes the shorter of the
/// two differentials as the minor axis, which over-blurs by levels when
/// they are nearly parallel), scaled by kEwaFootprintScale, the minor axis
/// widened to major / maxAniso. Branch-free (selects only), so ewaBatch's
/// loop over a batch vectorises; the same operations as one lookup's.
inline EwaAxes ewaAxes(float dsdx, float dtdx, float dsdy, float dtdy, float maxAniso) {
    const double m00 = double(dsdx) * dsdx + double(dsdy) * dsdy;
    const double m01 = double(dsdx) * dtdx + double(dsdy) * dtdy;
    const double m11 = double(dtdx) * dtdx + double(dtdy) * dtdy;
    const double tr = m00 + m11, diff = m00 - m11;
    const double root = std::sqrt(diff * diff + 4 * m01 * m01);
    const double l1 = 0.5 * (tr + root), l2 = std::max(0.0, 0.5 * (tr - root));
    const double major = std::sqrt(l1) * kEwaFootprintScale;
    double minor = std::sqrt(l2) * kEwaFootprintScale;
    // Major axis direction: the eigenvector of l1, (m01, l1 − m00); when that
    // vanishes (M diagonal) the larger diagonal entry's axis.
    double ex = m01, ey = l1 - m00;
    const bool diagonal = std::abs(ex) + std::abs(ey) < 1e-300 * (1 + l1);
    ex = diagonal ? (m00 >= m11 ? 1 : 0) : ex;
    ey = diagonal ? (m00 >= m11 ? 0 : 1) : ey;
    const double big = std::max(std::abs(ex), std::abs(ey));  // scaled so the squares cannot under- or overflow
    ex /= big;
    ey /= big;
    const double el = std::sqrt(ex * ex + ey * ey);
    ex /= el;
    ey /= el;
    // Clamp the eccentricity: widen the minor axis to major / maxAnisotropy.
    minor = minor * maxAniso < major ? major / maxAniso : minor;
    return {major, minor, ex, ey};
}

/// ewaAxes of n lookups (a loop the compiler vectorises).
void ewaAxesBatch(const float* __restrict dsdx, const float* __restrict dtdx, const float* __restrict dsdy,
                  const float* __restrict dtdy, size_t n, float maxAniso, EwaAxes* __restrict out) {
    for (size_t i = 0; i < n; ++i) out[i] = ewaAxes(dsdx[i], dtdx[i], dsdy[i], dtdy[i], maxAniso);
}

}  // namespace

bool MipMap::ewaPlan(float s, float t, float dsdx, float dtdx, float dsdy, float dtdy, float maxAniso, Wrap wrap,
                     EwaPlan& plan, float* out) const {
    return ewaPlanFrom(ewaAxes(dsdx, dtdx, dsdy, dtdy, maxAniso), s, t, dsdx, dtdx, dsdy, dtdy, wrap, plan, out);
}

bool MipMap::ewaPlanFrom(const EwaAxes& axes, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy,
                         Wrap wrap, EwaPlan& plan, float* out) const {
    const int top = levels() - 1;
    float d[4] = {dsdx, dtdx, dsdy, dtdy};
    for (float& v : d) {
        if (v != v) return bilinear(0, s, t, wrap, out), false;  // NaN: no footprint known, read the point
        if (std::isinf(v)) return bilinear(top, s, t, wrap, out), false;
    }
    const double major = axes.major, minor = axes.minor, ex = axes.ex, ey = axes.ey;
    if (!(major > 0)) return bilinear(0, s, t, wrap, out), false;  // a point
    // Level from the minor axis (in texels of level 0's larger side).
    int maxDim = std::max(levels_[0].width, levels_[0].height);
    double lod = std::log2(minor * maxDim);
    if (!(lod > 0)) lod = 0;
    if (lod >= top) return bilinear(top, s, t, wrap, out), false;  // beyond the pyramid: its top
    plan.level = floorSmall(lod);  // 0 ≤ lod < top
    plan.f = float(lod - plan.level);
    for (int k = 0; k < 2; ++k) {
        const ImageLevel& l = levels_[plan.level + k];
        // Axes in this level's texel units; y runs down, so t flips.
        plan.axis0[k][0] = float(major * ex * l.width);
        plan.axis0[k][1] = float(-major * ey * l.height);
        plan.axis1[k][0] = float(-minor * ey * l.width);
        plan.axis1[k][1] = float(-minor * ex * l.height);
    }
    return true;
}

void MipMap::ewa(float s, float t, float dsdx, float dtdx, float dsdy, float dtdy, float maxAniso, Wrap wrap,
                 float* out) const {
    EwaPlan plan;
    if (!ewaPlan(s, t, dsdx, dtdx, dsdy, dtdy, maxAniso, wrap, plan, out)) return;
    float a[4], b[4];
    for (int k = 0; k < 2; ++k) ewaLevel(plan.level + k, s, t, plan.axis0[k], plan.axis1[k], wrap, k == 0 ? a : b);
    for (int k = 0; k < channels_; ++k) out[k] = lerp(plan.f, a[k], b[k]);
}

void MipMap::ewaBatch(const float* s, const float* t, const float* dsdx, const float* dtdx, const float* dsdy,
                      const float* dtdy, size_t n, float maxAniso, Wrap wrap, float* out,
                      EwaScratch& scratch) const {
    const int nc = channels_;
    // Plans and jobs for the batch; lookups without a job are done directly.
    auto& plans = scratch.plans;
    auto& jobs = scratch.jobs;
    auto& results = scratch.results;
    auto& jobOf = scratch.jobOf;  // per lookup and level: index into jobs, −1 = done directly
    auto& direct = scratch.direct;
    auto& planned = scratch.planned;
    plans.assign(n, EwaPlan{});
    jobOf.assign(2 * n, -1);
    direct.resize(2 * n * 4);
    jobs.clear();
    planned.assign(n, 0);
    // The axes of every lookup in one loop the compiler vectorises, then
    // each lookup's checks and levels.
    auto& axes = scratch.axes;
    axes.resize(n);
    ewaAxesBatch(dsdx, dtdx, dsdy, dtdy, n, maxAniso, axes.data());
    for (size_t i = 0; i < n; ++i)
        planned[i] = ewaPlanFrom(axes[i], s[i], t[i], dsdx[i], dtdx[i], dsdy[i], dtdy[i], wrap, plans[i],
                                 &out[i * nc]);
    // Both levels' ellipses of every lookup in one loop (vectorised; the
    // lookups without a plan have zero axes, their ellipses unused).
    auto& ellipses = scratch.ellipses;
    ellipses.resize(2 * n);
    ewaEllipseBatch(plans.data(), n, ellipses.data());
    // The finer level's jobs first, then the coarser: jobs that run side by
    // side in the vector lanes are then of about the same size.
    for (int k = 0; k < 2; ++k)
        for (size_t i = 0; i < n; ++i) {
            if (!planned[i]) continue;
            // Set up in place: a copy of the job just written (its
            // reference texel stored a float at a time) would stall on it.
            const int level = plans[i].level + k;
            jobs.emplace_back();
            if (ewaJobFrom(ellipses[k * n + i], level, s[i], t[i], wrap, jobs.back())) {
                jobOf[2 * i + k] = int(jobs.size()) - 1;
            } else {
                jobs.pop_back();
                bilinear(level, s[i], t[i], wrap, &direct[(2 * i + k) * 4]);
            }
        }
    results.assign(jobs.size(), EwaResult{});
    ewaRun(jobs.data(), jobs.size(), results.data());
    for (size_t i = 0; i < n; ++i) {
        if (!planned[i]) continue;
        float* v[2] = {&direct[2 * i * 4], &direct[(2 * i + 1) * 4]};
        for (int k = 0; k < 2; ++k) {
            int j = jobOf[2 * i + k];
            if (j >= 0) ewaFinish(plans[i].level + k, s[i], t[i], wrap, jobs[j], results[j], v[k]);
        }
        for (int c = 0; c < nc; ++c) out[i * nc + c] = lerp(plans[i].f, v[0][c], v[1][c]);
    }
}

}  // namespace texbake
