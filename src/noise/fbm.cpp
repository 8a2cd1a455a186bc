#include "noise/fbm.h"

#include <algorithm>
#include <cmath>

namespace texbake {

namespace {

inline float smoothStep(float a, float b, float x) {
    float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
    return t * t * (3 - 2 * t);
}

}  // namespace

float octaveCount(float dx2, float dy2, int maxOctaves) {
    float len2 = std::max(dx2, dy2);
    if (!(len2 == len2)) return 0.0f;                       // NaN footprint: the filtered mean
    if (len2 <= 0) return float(maxOctaves);                // a point: every octave
    float n = -1.0f - 0.5f * std::log2(len2);
    return std::clamp(n, 0.0f, float(maxOctaves));          // +inf → 0, −inf → max
}

void octaveSum(const OctaveSettings& s, const TexCoord3D& tc, double scale, float* out, size_t n, OctaveScratch& w) {
    w.x.resize(n);
    w.y.resize(n);
    w.z.resize(n);
    w.n.resize(n);
    w.value.resize(n);
    const float sc2 = float(scale * scale);
    int needed = 0;
    for (size_t i = 0; i < n; ++i) {
        if (s.clamp) {
            float dx2 = (tc.dpdx.x[i] * tc.dpdx.x[i] + tc.dpdx.y[i] * tc.dpdx.y[i] + tc.dpdx.z[i] * tc.dpdx.z[i]) * sc2;
            float dy2 = (tc.dpdy.x[i] * tc.dpdy.x[i] + tc.dpdy.y[i] * tc.dpdy.y[i] + tc.dpdy.z[i] * tc.dpdy.z[i]) * sc2;
            w.n[i] = octaveCount(dx2, dy2, s.maxOctaves);
        } else {
            w.n[i] = float(s.maxOctaves);
        }
        needed = std::max(needed, std::min(s.maxOctaves, int(std::ceil(w.n[i]))));
        out[i] = 0;
    }
    double lambda = scale;
    float o = 1;
    NoisePeriod per = s.period;
    for (int k = 0; k < s.maxOctaves; ++k) {
        if (k < needed) {
            for (size_t i = 0; i < n; ++i) {
                w.x[i] = tc.p.x[i] * lambda;
                w.y[i] = tc.p.y[i] * lambda;
                w.z[i] = tc.p.z[i] * lambda;
            }
            noise(*s.lattice, w.x.data(), w.y.data(), w.z.data(), w.value.data(), n, per);
        }
        for (size_t i = 0; i < n; ++i) {
            float nk = w.n[i];
            float full = float(k) < std::floor(nk) ? 1.0f : 0.0f;
            bool partial = k == int(std::floor(nk)) && k < s.maxOctaves;
            float v = k < needed ? w.value[i] : 0.0f;
            if (!s.turbulence) {
                // pbrt's FBm: whole octaves, then the next one faded in.
                float weight = full + (partial ? smoothStep(0.3f, 0.7f, nk - std::floor(nk)) : 0.0f);
                out[i] += weight != 0 ? o * weight * v : 0.0f;
            } else if (full != 0) {
                out[i] += o * std::abs(v);
            } else if (partial) {
                float t = smoothStep(0.3f, 0.7f, nk - std::floor(nk));
                out[i] += o * (s.absMean + t * (std::abs(v) - s.absMean));
            } else {
                // Octaves finer than the filter add their mean. pbrt starts this
                // loop at the partial octave again, counting it twice, so its
                // value jumps where n crosses a whole number.
                out[i] += o * s.absMean;
            }
        }
        lambda *= s.lacunarity();
        o *= s.omega;
        if (per.any()) {
            per.x *= 2;
            per.y *= 2;
            per.z *= 2;
        }
    }
}

}  // namespace texbake
