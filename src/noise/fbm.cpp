#include "noise/fbm.h"

#include <algorithm>
#include <cmath>

#include "core/finite.h"
#include "noise/kernels.h"

namespace texbake {

float octaveCount(float dx2, float dy2, int maxOctaves) {
    float len2 = std::max(dx2, dy2);
    if (!(len2 == len2)) return 0.0f;                       // NaN footprint: the filtered mean
    if (len2 <= 0) return float(maxOctaves);                // a point: every octave
    float n = -1.0f - 0.5f * std::log2(len2);
    return std::clamp(n, 0.0f, float(maxOctaves));          // +inf → 0, −inf → max
}

namespace {

inline float smoothStep01(float t) { return t * t * (3 - 2 * t); }

/// The next octave's period: with a period, lacunarity 2 doubles it.
inline NoisePeriod doubled(NoisePeriod p) { return p.any() ? NoisePeriod{2 * p.x, 2 * p.y, 2 * p.z} : p; }

/// The (fractional) octave count of sample i: clamped by its footprint
/// (scaled by √sc2), or every octave without the clamp.
/// The same from the footprint's two vectors (ax, ay, az), (bx, by, bz).
/// The footprint's two squared lengths, scaled.
inline void lengths2(float ax, float ay, float az, float bx, float by, float bz, float sc2, float& dx2, float& dy2) {
    dx2 = (ax * ax + ay * ay + az * az) * sc2;
    dy2 = (bx * bx + by * by + bz * bz) * sc2;
}
inline float octavesFor(const OctaveSettings& s, float ax, float ay, float az, float bx, float by, float bz,
                        float sc2) {
    if (!s.clamp) return float(s.maxOctaves);
    float dx2, dy2;
    lengths2(ax, ay, az, bx, by, bz, sc2, dx2, dy2);
    return octaveCount(dx2, dy2, s.maxOctaves);
}
inline float octavesAt(const OctaveSettings& s, const TexCoord3D& tc, size_t i, float sc2) {
    return octavesFor(s, tc.dpdx.x[i], tc.dpdx.y[i], tc.dpdx.z[i], tc.dpdy.x[i], tc.dpdy.y[i], tc.dpdy.z[i], sc2);
}

/// octavesFor without its log2 where the clamp decides: a footprint with
/// len² ≤ `every` = 2^−2(maxOctaves+1) has every octave, one with len² ≥ ¼
/// none. Those are octaveCount's values there: log2 is exact at powers of
/// two and faithfully rounded elsewhere (glibc's log2f: under 0.76 ulp), so
/// below the first bound it returns at most the bound's exponent and above
/// the second at least −2; −1 − ½·log2(len²) is then at least maxOctaves,
/// or at most 0, and the clamp gives exactly those. NaN: the count needs log2 (octavesFor then).
/// Branch-free, so its loops vectorise; `every` from everyOctaveBound.
inline float octavesQuick(const OctaveSettings& s, float ax, float ay, float az, float bx, float by, float bz,
                          float sc2, float every) {
    float dx2, dy2;
    lengths2(ax, ay, az, bx, by, bz, sc2, dx2, dy2);
    const float len2 = std::max(dx2, dy2);  // octaveCount's max, its NaN case included
    const float quick = !(len2 == len2) ? 0.0f : len2 <= every ? float(s.maxOctaves) : len2 >= 0.25f ? 0.0f : NAN;
    return s.clamp ? quick : float(s.maxOctaves);
}
inline float everyOctaveBound(int maxOctaves) { return std::ldexp(1.0f, -2 * (maxOctaves + 1)); }

}  // namespace

void octaveSum(const OctaveSettings& s, const TexCoord3D& tc, double scale, float* out, size_t n, OctaveScratch& w) {
    if (s.filter) return octaveSumFiltered(s, tc, scale, out, n);
    w.n.resize(n);
    if (!s.clamp) {  // octavesQuick's value without the clamp, and the footprint not read
        std::fill(w.n.begin(), w.n.end(), float(s.maxOctaves));
        return noiseKernels().octaves(s, scale, s.lacunarity(), tc.p.x.data(), tc.p.y.data(), tc.p.z.data(),
                                      nullptr, w.n.data(), out, n);
    }
    const float sc2 = float(scale * scale), every = everyOctaveBound(s.maxOctaves);
    for (size_t i = 0; i < n; ++i)
        w.n[i] = octavesQuick(s, tc.dpdx.x[i], tc.dpdx.y[i], tc.dpdx.z[i], tc.dpdy.x[i], tc.dpdy.y[i], tc.dpdy.z[i],
                              sc2, every);
    for (size_t i = 0; i < n; ++i)
        if (w.n[i] != w.n[i]) w.n[i] = octavesAt(s, tc, i, sc2);
    noiseKernels().octaves(s, scale, s.lacunarity(), tc.p.x.data(), tc.p.y.data(), tc.p.z.data(), nullptr,
                           w.n.data(), out, n);
}

void octaveSumAffine(const OctaveSettings& s, const Transform& m, const SampleBatch& b, double scale, float* out,
                     OctaveScratch& w) {
    const size_t n = b.n;
    w.n.resize(n);
    if (!s.clamp) {  // as octaveSum
        std::fill(w.n.begin(), w.n.end(), float(s.maxOctaves));
        return noiseKernels().octaves(s, scale, s.lacunarity(), b.p.x.data(), b.p.y.data(), b.p.z.data(),
                                      m.m.data(), w.n.data(), out, n);
    }
    const float sc2 = float(scale * scale), every = everyOctaveBound(s.maxOctaves);
    // octavesAt over SolidMapping::map3D's differentials, computed in place:
    // first where the clamp decides, then the rest with log2.
    auto count = [&](size_t i, auto f) {
        const Vec3 a = m.applyVector({b.dpdx.x[i], b.dpdx.y[i], b.dpdx.z[i]});
        const Vec3 c = m.applyVector({b.dpdy.x[i], b.dpdy.y[i], b.dpdy.z[i]});
        return f(finiteOr0(a.x), finiteOr0(a.y), finiteOr0(a.z), finiteOr0(c.x), finiteOr0(c.y), finiteOr0(c.z));
    };
    for (size_t i = 0; i < n; ++i)
        w.n[i] = count(i, [&](float ax, float ay, float az, float bx, float by, float bz) {
            return octavesQuick(s, ax, ay, az, bx, by, bz, sc2, every);
        });
    for (size_t i = 0; i < n; ++i)
        if (w.n[i] != w.n[i])
            w.n[i] = count(i, [&](float ax, float ay, float az, float bx, float by, float bz) {
                return octavesFor(s, ax, ay, az, bx, by, bz, sc2);
            });
    noiseKernels().octaves(s, scale, s.lacunarity(), b.p.x.data(), b.p.y.data(), b.p.z.data(), m.m.data(),
                           w.n.data(), out, n);
}


namespace {

/// One chunk of octaveSumFiltered's samples (at most kRun) and its state.
/// Per sample: its edges' lengths in spacings; per octave its grid (na × nb
/// points, the first at (x0, y0, z0), steps (ax, ay, az) along dpdx and
/// (bx, by, bz) along dpdy, all in the octave's cells), the grid point it is
/// at (ia, ib) and the sum so far.
struct FilteredRun {
    static constexpr size_t kRun = 64;
    static constexpr float kMaxAxis = 64;
    size_t m = 0;
    const double *px, *py, *pz;
    const float *dxx, *dxy, *dxz, *dyx, *dyy, *dyz;
    alignas(64) double x[kRun], y[kRun], z[kRun], x0[kRun], y0[kRun], z0[kRun];
    alignas(64) double ax[kRun], ay[kRun], az[kRun], bx[kRun], by[kRun], bz[kRun], ia[kRun], ib[kRun], na[kRun];
    alignas(64) double nb[kRun];
    alignas(64) float v[kRun], acc[kRun], la[kRun], lb[kRun], fade[kRun], coarse[kRun], extra[kRun];
    alignas(64) int32_t count[kRun];

    /// Samples [base, base + m): their edges' lengths and the coarse octaves
    /// (one point each: both edges under a spacing).
    void start(const OctaveSettings& s, const TexCoord3D& tc, double scale, size_t base, size_t count_) {
        m = count_;
        px = tc.p.x.data() + base, py = tc.p.y.data() + base, pz = tc.p.z.data() + base;
        dxx = tc.dpdx.x.data() + base, dxy = tc.dpdx.y.data() + base, dxz = tc.dpdx.z.data() + base;
        dyx = tc.dpdy.x.data() + base, dyy = tc.dpdy.y.data() + base, dyz = tc.dpdy.z.data() + base;
        const float inv = 1.0f / kFilterSpacing;
        for (size_t i = 0; i < m; ++i) {
            la[i] = std::sqrt(dxx[i] * dxx[i] + dxy[i] * dxy[i] + dxz[i] * dxz[i]) * inv;
            lb[i] = std::sqrt(dyx[i] * dyx[i] + dyy[i] * dyy[i] + dyz[i] * dyz[i]) * inv;
            coarse[i] = 0;
            extra[i] = 0;
        }
        double lambda = scale;
        for (int k = 0; k < s.maxOctaves; ++k, lambda *= s.lacunarity()) {
            const float l = float(lambda);
            for (size_t i = 0; i < m; ++i)
                coarse[i] += (l * la[i] <= 1.0f && l * lb[i] <= 1.0f && coarse[i] == float(k)) ? 1.0f : 0.0f;
        }
    }

    /// Octave k (frequency lambda): each sample's grid size and fade; the
    /// chunk's largest point count.
    int grids(int k, double lambda) {
        const float cap = kFilterMaxPoints;
        int most = 0;
        const float l = float(lambda);
        for (size_t i = 0; i < m; ++i) {
            // Points along each edge: its length in this octave's cells over the spacing.
            const float ea = l * la[i], eb = l * lb[i];  // NaN for a NaN footprint
            const float ra = std::max(1.0f, ea), rb = std::max(1.0f, eb);
            const float points = ra * rb;
            // The two coarsest octaves, the largest, may take 4× and 2× as many points.
            const float capk = k == 0 ? 4 * cap : k == 1 ? 2 * cap : cap;
            const bool take = points <= capk && ea <= kMaxAxis && eb <= kMaxAxis && float(k) >= coarse[i];
            fade[i] = 1.0f - smoothStep01(std::clamp(2.0f * points / capk - 1.0f, 0.0f, 1.0f));
            const float ra1 = take ? ra : 1.0f, rb1 = take ? rb : 1.0f;
            const int32_t ca = int32_t(ra1) + (float(int32_t(ra1)) < ra1);  // ⌈r⌉
            const int32_t cb = int32_t(rb1) + (float(int32_t(rb1)) < rb1);
            count[i] = take ? ca * cb : 0;
            na[i] = ca;
            nb[i] = cb;
            most = std::max(most, count[i]);
        }
        return most;
    }

    /// Octave k's grid means, their difference from the octave's mean (which
    /// the kernel added) times its amplitude and fade added to extra.
    void average(const OctaveSettings& s, const NoiseKernels& kernels, double lambda, float amp, NoisePeriod per,
                 int most) {
        const float mean = s.turbulence ? s.absMean : 0.0f;
        for (size_t i = 0; i < m; ++i) {
            const double fa = lambda / na[i], fb = lambda / nb[i];
            ax[i] = fa * dxx[i];
            ay[i] = fa * dxy[i];
            az[i] = fa * dxz[i];
            bx[i] = fb * dyx[i];
            by[i] = fb * dyy[i];
            bz[i] = fb * dyz[i];
            // The first point: half a step in from the corner p − dpdx/2 − dpdy/2.
            const double ca = 0.5 * (1 - na[i]), cb = 0.5 * (1 - nb[i]);
            x0[i] = lambda * px[i] + ca * ax[i] + cb * bx[i];
            y0[i] = lambda * py[i] + ca * ay[i] + cb * by[i];
            z0[i] = lambda * pz[i] + ca * az[i] + cb * bz[i];
            ia[i] = ib[i] = 0;
            acc[i] = 0;
        }
        // Point q of sample i is grid point (q mod na, q div na) of its grid.
        for (int q = 0; q < most; ++q) {
            for (size_t i = 0; i < m; ++i) {
                x[i] = x0[i] + ia[i] * ax[i] + ib[i] * bx[i];
                y[i] = y0[i] + ia[i] * ay[i] + ib[i] * by[i];
                z[i] = z0[i] + ia[i] * az[i] + ib[i] * bz[i];
            }
            kernels.noise(*s.lattice, x, y, z, v, m, per);
            for (size_t i = 0; i < m; ++i) {
                const float value = s.turbulence ? std::abs(v[i]) : v[i];
                acc[i] += q < count[i] ? value : 0.0f;
                const bool wrap = ia[i] + 1 == na[i];
                ia[i] = wrap ? 0.0 : ia[i] + 1;
                ib[i] = wrap ? ib[i] + 1 : ib[i];
            }
        }
        for (size_t i = 0; i < m; ++i)
            extra[i] += count[i] ? amp * fade[i] * (acc[i] / float(count[i]) - mean) : 0.0f;
    }
};

}  // namespace

void octaveSumFiltered(const OctaveSettings& s, const TexCoord3D& tc, double scale, float* out, size_t n) {
    const double lacunarity = s.lacunarity();
    const NoiseKernels& kernels = noiseKernels();
    FilteredRun r;  // about 10 KB: on the stack, as the arrays were
    for (size_t base = 0; base < n; base += FilteredRun::kRun) {
        r.start(s, tc, scale, base, std::min(FilteredRun::kRun, n - base));
        // The coarse octaves summed by the octave kernel; it adds the mean for the rest.
        kernels.octaves(s, scale, lacunarity, r.px, r.py, r.pz, nullptr, r.coarse, out + base, r.m);
        double lambda = scale;
        float amp = 1;
        NoisePeriod per = s.period;
        const float first = *std::min_element(r.coarse, r.coarse + r.m), last = *std::max_element(r.coarse, r.coarse + r.m);
        for (int k = 0; k < s.maxOctaves; ++k, lambda *= lacunarity, amp *= s.omega, per = doubled(per)) {
            if (float(k) < first) continue;  // coarse for every sample
            const int most = r.grids(k, lambda);
            if (most == 0 && float(k) >= last) break;  // only means from here on
            if (most > 0) r.average(s, kernels, lambda, amp, per, most);
        }
        for (size_t i = 0; i < r.m; ++i) out[base + i] += r.extra[i];
    }
}

void octaveSumGradient(const OctaveSettings& s, const TexCoord3D& tc, double scale, const TexCoord3D& along,
                       float* ddu, float* ddv, size_t n) {
    const float sc2 = float(scale * scale);
    auto smooth = [](float x) { return smoothStep01(std::clamp((x - 0.3f) / 0.4f, 0.0f, 1.0f)); };  // the kernels' smoothStep(0.3, 0.7, x)
    const double lacunarity = s.lacunarity();
    const NoiseKernels& kernels = noiseKernels();
    // A chunk of samples at a time, octave by octave, each octave's noise
    // gradients (and for turbulence its values) by the batch kernels; per
    // sample the same terms are added in the same order as a sample-by-sample
    // loop over noiseGradient would add them.
    constexpr size_t kRun = 64;
    float nk[kRun], fl[kRun], v[kRun];
    double gx[kRun], gy[kRun], gz[kRun], x[kRun], y[kRun], z[kRun], ox[kRun], oy[kRun], oz[kRun];
    for (size_t base = 0; base < n; base += kRun) {
        const size_t m = std::min(kRun, n - base);
        int needed = 0;  // octaves k with k ≤ ⌊count⌋ for some sample
        for (size_t i = 0; i < m; ++i) {
            nk[i] = octavesAt(s, tc, base + i, sc2);
            fl[i] = std::floor(nk[i]);
            needed = std::max(needed, int(fl[i]) + 1);
            gx[i] = gy[i] = gz[i] = 0;
        }
        double lambda = scale, amp = 1;
        NoisePeriod per = s.period;
        for (int k = 0; k < std::min(s.maxOctaves, needed); ++k) {
            for (size_t i = 0; i < m; ++i) {
                x[i] = tc.p.x[base + i] * lambda;
                y[i] = tc.p.y[base + i] * lambda;
                z[i] = tc.p.z[base + i] * lambda;
            }
            kernels.gradient(*s.lattice, x, y, z, m, per, ox, oy, oz);  // d/dp of noise(λ p) is λ ∇noise
            if (s.turbulence) kernels.noise(*s.lattice, x, y, z, v, m, per);
            for (size_t i = 0; i < m; ++i) {
                if (!(float(k) <= fl[i])) continue;
                // Whole octaves at full weight, the partial one faded in.
                const double weight = float(k) < fl[i] ? 1.0 : double(smooth(nk[i] - fl[i]));
                if (weight == 0) continue;
                double f = amp * weight * lambda;
                if (s.turbulence) f *= v[i] > 0 ? 1 : v[i] < 0 ? -1 : 0;
                gx[i] += f * ox[i];
                gy[i] += f * oy[i];
                gz[i] += f * oz[i];
            }
            lambda *= lacunarity;
            amp *= s.omega;
            per = doubled(per);
        }
        for (size_t i = 0; i < m; ++i) {
            const size_t j = base + i;
            ddu[j] = float(gx[i] * along.dpdx.x[j] + gy[i] * along.dpdx.y[j] + gz[i] * along.dpdx.z[j]);
            ddv[j] = float(gx[i] * along.dpdy.x[j] + gy[i] * along.dpdy.y[j] + gz[i] * along.dpdy.z[j]);
        }
    }
}

void fbm(const NoiseLattice& lattice, const double* x, const double* y, const double* z, float* out, size_t n,
         int octaves, double lacunarity, float omega) {
    OctaveSettings s;
    s.lattice = &lattice;
    s.omega = omega;
    s.maxOctaves = octaves;
    // Every sample has all octaves; in runs of 1024 (a multiple of the
    // kernels' 64-sample chunks), so the counts need no heap or per-thread buffer.
    constexpr size_t kRun = 1024;
    float count[kRun];
    std::fill(count, count + kRun, float(octaves));
    for (size_t k = 0; k < n; k += kRun)
        noiseKernels().octaves(s, 1.0, lacunarity, x + k, y + k, z + k, nullptr, count, out + k,
                               std::min(kRun, n - k));
}

}  // namespace texbake
