// The noise family: reference values, precision far from the origin, range,
// the octave clamp, continuity, hard cases, tiling, and antialiasing quality.

#include <doctest/doctest.h>

#include <cstring>
#include <random>

#include "helpers.h"
#include "core/program.h"
#include "mappings/mapping.h"
#include "noise/fbm.h"
#include "noise/kernels.h"
#include "noise/noise.h"

using namespace texbake;

namespace {

// {x, y, z, Perlin's reference, pbrt's variant}: printed by
// tests/reference/perlin_reference.py, a line-for-line port of Perlin's
// published ImprovedNoise.java (2002) in double precision. The first and third
// rows are the values published in pbrt-notes.md.
const double kReference[][5] = {
    {3.14, 42, 7, 0.13691995878400012, 0.13691995878400012},
    {0.5, 0.5, 0.5, -0.25, -0.125},
    {19.3552566975, 95.5185077876, 5.5, 1.0363538112118025, 1.0363538112118025},
    {-1.25, 3.75, 0.125, -0.3398210265149828, -0.33323135337559506},
    {100.1, -200.2, 300.3, -0.52308448906691229, -0.52308448906691229},
    {0.1, 0.2, 0.3, 0.35122924878110723, 0.35872104023613444},
    {-7.7, -8.8, -9.9, -0.46332368452751282, -0.46332368452751282},
    {10000.37, 2.5, -0.61, -0.071404115950221309, -0.071404115950221309},
    {255.5, 0.5, 256.5, -0.25, -0.25},
    {12.3, 45.6, 78.9, 0.054269896637336223, 0.054269896637336223},
    {0.99, 0.01, 0.5, -0.50998502728206829, -0.50998502720977767},
    {-0.5, -0.5, 13.5, -0.75, -0.5},
};

std::string noiseGraph(const std::string& node, const std::string& transform, int w = 96, int h = 96) {
    return R"({"version": 1, "resolution": [)" + std::to_string(w) + "," + std::to_string(h) + R"(],
      "nodes": {"n": )" + node + R"(, "m": {"type": "mapping", "kind": "solid", "transform": )" + transform + R"(}},
      "outputs": [{"node": "n", "file": "n.exr", "dtype": "float"}]})";
}

double maxAbsDiff(const std::vector<float>& a, const std::vector<float>& b) {
    double m = 0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(double(a[i]) - b[i]));
    return m;
}

/// A footprint for octaveSum: one sample at p with edges a, b.
TexCoord3D footprint(Vec3 p, Vec3 a, Vec3 b) {
    TexCoord3D tc;
    tc.resize(1);
    tc.p.x[0] = p.x;
    tc.p.y[0] = p.y;
    tc.p.z[0] = p.z;
    tc.dpdx.x[0] = float(a.x);
    tc.dpdx.y[0] = float(a.y);
    tc.dpdx.z[0] = float(a.z);
    tc.dpdy.x[0] = float(b.x);
    tc.dpdy.y[0] = float(b.y);
    tc.dpdy.z[0] = float(b.z);
    return tc;
}

/// The FBm/turbulence of one point at a footprint of `width` (|dp/dx| = |dp/dy|).
float octaveAt(bool turbulence, float width, Vec3 p = {0.37, 1.91, 2.53}) {
    OctaveSettings s;
    s.lattice = &noiseLattice(0, NoiseVariant::Perlin);
    s.turbulence = turbulence;
    TexCoord3D tc = footprint(p, {width, 0, 0}, {0, width, 0});
    OctaveScratch w;
    float out;
    octaveSum(s, tc, 1.0, &out, 1, w);
    return out;
}

}  // namespace

TEST_CASE("noise equals Perlin's reference implementation, and pbrt's variant equals pbrt's Noise") {
    const NoiseLattice& perlin = noiseLattice(0, NoiseVariant::Perlin);
    const NoiseLattice& pbrt = noiseLattice(0, NoiseVariant::Pbrt);
    for (auto& r : kReference) {
        INFO("noise(" << r[0] << ", " << r[1] << ", " << r[2] << ")");
        // Float precision: the fraction is rounded to float before the fade.
        CHECK(noise(perlin, r[0], r[1], r[2]) == doctest::Approx(r[3]).epsilon(0).scale(1).epsilon(2e-6));
        CHECK(std::abs(noise(perlin, r[0], r[1], r[2]) - r[3]) < 2e-6);
        CHECK(std::abs(noise(pbrt, r[0], r[1], r[2]) - r[4]) < 2e-6);
    }
}

TEST_CASE("noise stays inside its true range, with the moments Perlin noise has") {
    const NoiseLattice& l = noiseLattice(0, NoiseVariant::Perlin);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> d(-300, 300);
    double maxAbs = 0, sum = 0, sumAbs = 0, sum2 = 0;
    const int n = 2000000;
    for (int i = 0; i < n; ++i) {
        float v = noise(l, d(rng), d(rng), d(rng));
        maxAbs = std::max(maxAbs, double(std::abs(v)));
        sum += v;
        sumAbs += std::abs(v);
        sum2 += double(v) * v;
    }
    MESSAGE("2e6 random points: max |noise| " << maxAbs << ", mean " << sum / n << ", E|noise| " << sumAbs / n
                                              << ", sigma " << std::sqrt(sum2 / n));
    // The published maximum is 1.0363538 (pbrt-notes.md); never clamp to [−1, 1].
    CHECK(maxAbs <= 1.0363539);
    CHECK(maxAbs > 0.95);
    CHECK(std::abs(noise(l, 19.3552566975, 95.5185077876, 5.5) - 1.0363538) < 1e-6);
    CHECK(std::abs(sum / n) < 0.002);
    CHECK(std::sqrt(sum2 / n) == doctest::Approx(0.27).epsilon(0.05));
    // kAbsNoiseMean, the turbulence stand-in, is this measured mean (±5 standard errors).
    CHECK(std::abs(sumAbs / n - kAbsNoiseMean) < 0.001);
}

TEST_CASE("noise through a solid mapping translated by multiples of 256 gives the same image up to 1e7") {
    auto base = testing::bakeFloat(noiseGraph(R"({"type": "noise", "mapping": "m"})", R"([{"scale": 7.3}])"));
    for (double k : {1.0, 3.0, 1000.0, 39063.0, 390625.0, 3906250.0}) {
        double off = 256 * k;  // up to 1.0e9 in texture space
        std::string t = R"([{"scale": 7.3}, {"translate": [)" + std::to_string(off) + "," + std::to_string(off) +
                        "," + std::to_string(-off) + "]}]";
        auto moved = testing::bakeFloat(noiseGraph(R"({"type": "noise", "mapping": "m"})", t));
        INFO("offset " << off);
        CHECK(maxAbsDiff(base, moved) <= 1e-4);
    }
    // Plain float arithmetic would already quantise: at 1e7 a float's step is 1.
    CHECK(float(1e7 + 0.3) == float(1e7));
}

TEST_CASE("the octave count follows the filter width: all at zero, pbrt's count at normal, none at huge or NaN") {
    CHECK(octaveCount(0, 0, 8) == 8);
    CHECK(octaveCount(0.0f, 0.0f, 3) == 3);
    // |dp| = 2^-5: n = −1 − ½·log2(2^-10) = 4 (pbrt's formula).
    float w = std::ldexp(1.0f, -5);
    CHECK(octaveCount(w * w, 0, 8) == doctest::Approx(4.0));
    CHECK(octaveCount(1e30f, 1e30f, 8) == 0);
    CHECK(octaveCount(HUGE_VALF, 0, 8) == 0);
    CHECK(octaveCount(NAN, 0, 8) == 0);
    // Fully minified: FBm is its mean 0, turbulence the clamped octaves' mean.
    CHECK(octaveAt(false, 1e20f) == 0);
    double mean = 0;
    for (int i = 0; i < 8; ++i) mean += std::pow(0.5, i) * kAbsNoiseMean;
    CHECK(octaveAt(true, 1e20f) == doctest::Approx(mean).epsilon(1e-5));
    // Zero footprint: all 8 octaves, equal to the unclamped sum.
    float all = octaveAt(false, 0);
    double direct = 0;
    for (int i = 0; i < 8; ++i) direct += std::pow(0.5, i) * noise(noiseLattice(0, NoiseVariant::Perlin), 0.37 * std::pow(1.99, i), 1.91 * std::pow(1.99, i), 2.53 * std::pow(1.99, i));
    CHECK(all == doctest::Approx(direct).epsilon(1e-5));
}

// The counts the octave clamp decides by comparison (every octave below
// len² = 2^−2(max+1), none from ¼ up) skip octaveCount's log2; the expected
// values here are the octave kernels summed with octaveCount's own counts,
// per sample, on footprints at, just inside and just outside both bounds,
// at random widths between them, and at zero, NaN and infinity — through
// octaveSum and the fused octaveSumAffine, at scales 1 and 2.
TEST_CASE("octave counts decided by the clamp alone are octaveCount's, at and beside its bounds") {
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> pos(-30, 30), logw(-26, 2);
    for (int maxOctaves : {1, 3, 8, 20}) {
        std::vector<float> widths;
        for (float bound : {std::ldexp(1.0f, -(maxOctaves + 1)), 0.5f})  // len = √(len²) at each bound
            for (float w : {bound, std::nextafter(bound, 0.0f), std::nextafter(bound, 1.0f), bound * 0.999f,
                            bound * 1.001f})
                widths.push_back(w);
        for (int i = 0; i < 120; ++i) widths.push_back(float(std::exp2(logw(rng))));
        widths.insert(widths.end(), {0.0f, NAN, HUGE_VALF, 1e-30f, 1e30f});
        for (double scale : {1.0, 2.0}) {
            OctaveSettings s;
            s.lattice = &noiseLattice(0, NoiseVariant::Perlin);
            s.maxOctaves = maxOctaves;
            s.clamp = true;
            const size_t n = widths.size();
            TexCoord3D tc;
            tc.resize(n);
            SampleBatch b;
            b.resize(n);
            std::vector<float> counts(n), countsFused(n);
            const float sc2 = float(scale * scale);
            for (size_t i = 0; i < n; ++i) {
                tc.p.x[i] = b.p.x[i] = pos(rng);
                tc.p.y[i] = b.p.y[i] = pos(rng);
                tc.p.z[i] = b.p.z[i] = pos(rng);
                // dpdx along x, dpdy a third as long along y: the longer decides.
                const float w = widths[i], w3 = w / 3;
                tc.dpdx.x[i] = b.dpdx.x[i] = w;
                tc.dpdx.y[i] = tc.dpdx.z[i] = b.dpdx.y[i] = b.dpdx.z[i] = 0;
                tc.dpdy.y[i] = b.dpdy.y[i] = w3;
                tc.dpdy.x[i] = tc.dpdy.z[i] = b.dpdy.x[i] = b.dpdy.z[i] = 0;
                counts[i] = octaveCount((w * w + 0 * 0 + 0 * 0) * sc2, (0 * 0 + w3 * w3 + 0 * 0) * sc2, maxOctaves);
                // The fused path takes non-finite differentials as 0, as
                // SolidMapping::map3D does.
                const float fw = std::isfinite(w) ? w : 0.0f, fw3 = std::isfinite(w3) ? w3 : 0.0f;
                countsFused[i] = octaveCount((fw * fw + 0 * 0 + 0 * 0) * sc2, (0 * 0 + fw3 * fw3 + 0 * 0) * sc2,
                                             maxOctaves);
            }
            std::vector<float> want(n), wantFused(n), got(n), fused(n);
            noiseKernels().octaves(s, scale, s.lacunarity(), tc.p.x.data(), tc.p.y.data(), tc.p.z.data(), nullptr,
                                   counts.data(), want.data(), n);
            noiseKernels().octaves(s, scale, s.lacunarity(), tc.p.x.data(), tc.p.y.data(), tc.p.z.data(), nullptr,
                                   countsFused.data(), wantFused.data(), n);
            OctaveScratch w;
            octaveSum(s, tc, scale, got.data(), n, w);
            octaveSumAffine(s, Transform(), b, scale, fused.data(), w);
            INFO("max octaves " << maxOctaves << ", scale " << scale);
            CHECK(std::memcmp(got.data(), want.data(), n * sizeof(float)) == 0);
            CHECK(std::memcmp(fused.data(), wantFused.data(), n * sizeof(float)) == 0);
        }
    }
}

// The fused path (octaveSumAffine: the solid mapping applied inside the
// octave kernel) must be a pure re-ordering of work: its expected values are
// the unfused path's own, the mapping's map3D arrays summed by octaveSum, to
// the bit, on points and footprints chosen to reach every branch (huge,
// negative, non-finite coordinates; zero, huge and NaN differentials).
TEST_CASE("a solid mapping fused into the octave sum gives the bits of its map3D arrays summed") {
    const char* transforms[] = {
        "[]",
        R"([{"scale": 4}, {"translate": [0, 0, 0.37]}])",
        R"([{"scale": [2, -3, 0.5]}, {"rotate": {"angle": 33, "axis": [1, 2, 3]}}, {"translate": [1e6, -7, 0]}])",
        R"([{"matrix": [1e200, 0, 0, 0, 0, 1e-200, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]}])",
    };
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> pos(-50, 50);
    std::uniform_real_distribution<float> diff(-0.3f, 0.3f);
    const size_t n = 333;  // not a multiple of the kernels' chunk
    SampleBatch b;
    b.resize(n);
    const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
    const double hardP[] = {0, -0.0, 1e17, -3e15, inf, -inf, nan, 255.999999, -1e-300};
    const float hardD[] = {0, 1e30f, -1e-30f, std::nanf(""), std::numeric_limits<float>::infinity(), 1e-3f};
    for (size_t i = 0; i < n; ++i) {
        b.p.x[i] = i % 7 == 3 ? hardP[i % 9] : pos(rng);
        b.p.y[i] = i % 11 == 5 ? hardP[(i / 11) % 9] : pos(rng);
        b.p.z[i] = pos(rng);
        for (Vec3Array<float>* d : {&b.dpdx, &b.dpdy}) {
            d->x[i] = i % 13 == 2 ? hardD[i % 6] : diff(rng);
            d->y[i] = diff(rng) * float(i % 5);
            d->z[i] = i % 17 == 1 ? hardD[(i / 17) % 6] : diff(rng) * 0.01f;
        }
    }
    int compared = 0;
    for (const char* t : transforms) {
        std::string g = R"({"version": 1, "nodes": {"m": {"type": "mapping", "kind": "solid", "transform": )" +
                        std::string(t) + R"(}, "f": {"type": "fbm", "mapping": "m"}}, "outputs": [{"node": "f", "file": "f.exr"}]})";
        auto cg = compile(testing::graphFromText(g));
        REQUIRE(cg->mappings.size() == 1);
        const Mapping& m = *cg->mappings[0].mapping;
        REQUIRE(m.affine3D() != nullptr);
        TexCoord3D tc;
        m.map3D(b, tc);
        for (NoiseVariant variant : {NoiseVariant::Perlin, NoiseVariant::Pbrt})
            for (int flags = 0; flags < 8; ++flags) {
                OctaveSettings s;
                s.lattice = &noiseLattice(3, variant);
                s.clamp = flags & 1;
                s.turbulence = flags & 2;
                if (flags & 4) s.period = {8, 16, 4};
                s.maxOctaves = 1 + flags % 8;
                for (double scale : {1.0, 0.1}) {
                    std::vector<float> unfused(n), fused(n);
                    OctaveScratch w;
                    octaveSum(s, tc, scale, unfused.data(), n, w);
                    octaveSumAffine(s, *m.affine3D(), b, scale, fused.data(), w);
                    INFO(t << " flags " << flags << " scale " << scale);
                    CHECK(std::memcmp(unfused.data(), fused.data(), n * sizeof(float)) == 0);
                    ++compared;
                }
            }
    }
    CHECK(compared == 4 * 2 * 8 * 2);
    // Only the solid mapping claims to be affine in 3D.
    for (const char* kind : {"uv", "spherical", "cylindrical", "planar"}) {
        auto cg = compile(testing::graphFromText(R"({"version": 1, "nodes": {"m": {"type": "mapping", "kind": ")" +
                                                 std::string(kind) + R"("}, "f": {"type": "uv", "mapping": "m"}}, "outputs": [{"node": "f", "file": "f.exr"}]})"));
        CHECK(cg->mappings[0].mapping->affine3D() == nullptr);
    }
}

// octaveSumGradient runs the octaves a chunk of samples at a time through
// the batch gradient kernel; its expected values are the sample-by-sample
// formulation it replaced, written out here: for each octave k up to the
// sample's count, amp·weight·λ·∇noise(λp) (times sign(noise) for
// turbulence), summed in octave order, then dotted with ∂p/∂u and ∂p/∂v.
TEST_CASE("the batched octave gradient gives the bits of a per-sample sum over noiseGradient") {
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> pos(-30, 30);
    std::uniform_real_distribution<float> d(-0.2f, 0.2f), width(0, 1);
    const size_t n = 201;
    TexCoord3D tc, along;
    tc.resize(n);
    along.resize(n);
    for (size_t i = 0; i < n; ++i) {
        tc.p.x[i] = i == 7 ? std::nan("") : pos(rng);
        tc.p.y[i] = pos(rng);
        tc.p.z[i] = i % 9 == 0 ? 1e16 : pos(rng);
        // Footprints from a point to a pixel of many octaves, so the counts
        // take whole, fractional and zero values.
        const float wdt = i % 4 == 0 ? 0.0f : std::pow(2.0f, -10 * width(rng));
        tc.dpdx.x[i] = wdt;
        tc.dpdx.y[i] = tc.dpdx.z[i] = 0;
        tc.dpdy.y[i] = wdt * 0.5f;
        tc.dpdy.x[i] = tc.dpdy.z[i] = 0;
        for (Vec3Array<float>* a : {&along.dpdx, &along.dpdy}) {
            a->x[i] = d(rng);
            a->y[i] = d(rng);
            a->z[i] = d(rng);
        }
    }
    auto smooth = [](float x) {
        float t = std::clamp((x - 0.3f) / 0.4f, 0.0f, 1.0f);
        return t * t * (3 - 2 * t);
    };
    for (int flags = 0; flags < 8; ++flags) {
        OctaveSettings s;
        s.lattice = &noiseLattice(5, flags & 4 ? NoiseVariant::Pbrt : NoiseVariant::Perlin);
        s.turbulence = flags & 1;
        s.clamp = !(flags & 2);
        if (flags & 4) s.period = {4, 4, 0};
        s.maxOctaves = 3 + flags;
        const double scale = 1.7;
        std::vector<float> ddu(n), ddv(n);
        octaveSumGradient(s, tc, scale, along, ddu.data(), ddv.data(), n);
        for (size_t i = 0; i < n; ++i) {
            const float sc2 = float(scale * scale);
            auto len2 = [&](const Vec3Array<float>& a) {
                return (a.x[i] * a.x[i] + a.y[i] * a.y[i] + a.z[i] * a.z[i]) * sc2;
            };
            const float nk = s.clamp ? octaveCount(len2(tc.dpdx), len2(tc.dpdy), s.maxOctaves) : float(s.maxOctaves);
            const float fl = std::floor(nk);
            double gx = 0, gy = 0, gz = 0, lambda = scale, amp = 1;
            NoisePeriod per = s.period;
            for (int k = 0; k < s.maxOctaves && float(k) <= fl; ++k) {
                const double weight = float(k) < fl ? 1.0 : double(smooth(nk - fl));
                if (weight != 0) {
                    const double x = tc.p.x[i] * lambda, y = tc.p.y[i] * lambda, z = tc.p.z[i] * lambda;
                    NoiseGradient g = noiseGradient(*s.lattice, x, y, z, per);
                    double f = amp * weight * lambda;
                    if (s.turbulence) {
                        const float v = noise(*s.lattice, x, y, z, per);
                        f *= v > 0 ? 1 : v < 0 ? -1 : 0;
                    }
                    gx += f * g.dx;
                    gy += f * g.dy;
                    gz += f * g.dz;
                }
                lambda *= s.lacunarity();
                amp *= s.omega;
                if (per.any()) per = {per.x * 2, per.y * 2, per.z * 2};
            }
            const float wu = float(gx * along.dpdx.x[i] + gy * along.dpdx.y[i] + gz * along.dpdx.z[i]);
            const float wv = float(gx * along.dpdy.x[i] + gy * along.dpdy.y[i] + gz * along.dpdy.z[i]);
            if (std::memcmp(&wu, &ddu[i], 4) || std::memcmp(&wv, &ddv[i], 4)) {
                FAIL_CHECK("flags " << flags << ", sample " << i << ": (" << ddu[i] << ", " << ddv[i] << ") against ("
                                    << wu << ", " << wv << ")");
                break;
            }
        }
    }
}

TEST_CASE("turbulence is continuous as the filter width crosses a whole octave count") {
    // pbrt counts octave ⌊n⌋ twice and jumps by 0.2·ω^(k−1)·(ω−1) there; here
    // both sides of every whole n must agree.
    for (int k = 1; k <= 7; ++k) {
        float width = std::ldexp(1.0f, -(k + 1));  // n = k exactly
        float below = octaveAt(true, width * 1.0005f), above = octaveAt(true, width * 0.9995f);
        INFO("n crossing " << k << ": " << below << " vs " << above);
        CHECK(std::abs(below - above) < 2e-3);
        float fb = octaveAt(false, width * 1.0005f), fa = octaveAt(false, width * 0.9995f);
        CHECK(std::abs(fb - fa) < 2e-3);
    }
}

TEST_CASE("the octave filter averages fbm and turbulence over random footprints: within half the clamp's error") {
    // Independent reference: the mean of the unclamped sum Σ ωᵏ noise(λᵏ q)
    // (|noise| for turbulence), written out here over the scalar noise(), at
    // a jittered 128 × 128 grid of points q = p + s·a + t·b, s, t in [−½, ½]:
    // the box average over the parallelogram that --reference estimates.
    // Footprints: edges of random directions in 3D, lengths log-uniform over
    // 0.003–3 cells of octave 0, one edge up to 100× the other. The issue's
    // claim for the filter is "at most half the clamp's RMSE"; it is checked
    // here against the exact average rather than a render.
    std::mt19937 rng(20261217);
    std::uniform_real_distribution<double> uni(0, 1);
    auto direction = [&] {
        for (;;) {
            Vec3 d{2 * uni(rng) - 1, 2 * uni(rng) - 1, 2 * uni(rng) - 1};
            double l = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
            if (l > 0.1 && l <= 1) return Vec3{d.x / l, d.y / l, d.z / l};
        }
    };
    const NoiseLattice& lattice = noiseLattice(0, NoiseVariant::Perlin);
    const int kOctaves = 6, kGrid = 128;
    for (bool turbulence : {false, true}) {
        OctaveSettings s;
        s.lattice = &lattice;
        s.maxOctaves = kOctaves;
        s.turbulence = turbulence;
        OctaveSettings filtered = s, clamped = s;
        filtered.clamp = false;
        filtered.filter = true;
        double sqF = 0, sqC = 0, worstF = 0, worstC = 0;
        const int kFootprints = 48;
        for (int f = 0; f < kFootprints; ++f) {
            Vec3 p{100 * uni(rng) - 50, 100 * uni(rng) - 50, 100 * uni(rng) - 50};
            double la = 0.003 * std::pow(1000.0, uni(rng)), lb = la * std::pow(100.0, uni(rng) - 0.5);
            Vec3 da = direction(), db = direction();
            Vec3 a{la * da.x, la * da.y, la * da.z}, b{lb * db.x, lb * db.y, lb * db.z};
            double sum = 0;
            for (int i = 0; i < kGrid; ++i)
                for (int j = 0; j < kGrid; ++j) {
                    double u = (i + uni(rng)) / kGrid - 0.5, v = (j + uni(rng)) / kGrid - 0.5;
                    double x = p.x + u * a.x + v * b.x, y = p.y + u * a.y + v * b.y, z = p.z + u * a.z + v * b.z;
                    double lambda = 1, amp = 1, value = 0;
                    for (int k = 0; k < kOctaves; ++k, lambda *= s.lacunarity(), amp *= s.omega) {
                        double nv = noise(lattice, lambda * x, lambda * y, lambda * z);
                        value += amp * (turbulence ? std::abs(nv) : nv);
                    }
                    sum += value;
                }
            const double exact = sum / (kGrid * kGrid);
            TexCoord3D tc = footprint(p, a, b);
            OctaveScratch w;
            float fv, cv;
            octaveSum(filtered, tc, 1.0, &fv, 1, w);
            octaveSum(clamped, tc, 1.0, &cv, 1, w);
            INFO((turbulence ? "turbulence" : "fbm") << ", edges " << la << " and " << lb << " cells: average "
                                                      << exact << ", filter " << fv << ", clamp " << cv);
            REQUIRE(std::isfinite(fv));
            sqF += (fv - exact) * (fv - exact);
            sqC += (cv - exact) * (cv - exact);
            worstF = std::max(worstF, std::abs(fv - exact));
            worstC = std::max(worstC, std::abs(cv - exact));
        }
        const double rmsF = std::sqrt(sqF / kFootprints), rmsC = std::sqrt(sqC / kFootprints);
        MESSAGE(std::string(turbulence ? "turbulence" : "fbm") << " over " << kFootprints << " footprints against the "
                << kGrid << "x" << kGrid << " average: filter RMS " << rmsF << " (worst " << worstF
                << "), clamp RMS " << rmsC << " (worst " << worstC << ")");
        CHECK(rmsF <= 0.5 * rmsC);
        CHECK(worstF < worstC);
    }
}

TEST_CASE("the octave filter of a point is the unclamped sum to the bit; of a huge or NaN footprint, the mean") {
    // A point has nothing to average: every octave is taken at the centre,
    // as aamode none takes it. A footprint of 10^30 cells (or NaN) averages
    // every octave to its mean over space: 0 for fbm, Σ ωᵏ·absMean for
    // turbulence (the mean the clamp substitutes, kAbsNoiseMean).
    const NoiseLattice& lattice = noiseLattice(7, NoiseVariant::Perlin);
    for (bool turbulence : {false, true}) {
        OctaveSettings s;
        s.lattice = &lattice;
        s.maxOctaves = 8;
        s.turbulence = turbulence;
        s.clamp = false;
        OctaveSettings f = s;
        f.filter = true;
        OctaveScratch w;
        for (Vec3 p : {Vec3{0.3, 0.2, 0.1}, Vec3{-123.456, 7.5, 1e6}, Vec3{1e9, -1e9, 3}}) {
            TexCoord3D tc = footprint(p, {0, 0, 0}, {0, 0, 0});
            float none, filtered;
            octaveSum(s, tc, 1.0, &none, 1, w);
            octaveSum(f, tc, 1.0, &filtered, 1, w);
            INFO("point " << p.x << ", " << p.y << ", " << p.z);
            CHECK(std::memcmp(&none, &filtered, sizeof none) == 0);
        }
        double mean = 0;
        for (int k = 0; k < 8; ++k) mean += std::pow(0.5, k) * (turbulence ? kAbsNoiseMean : 0.0);
        for (double e : {1e30, double(NAN), double(HUGE_VAL)}) {
            TexCoord3D tc = footprint({0.3, 0.2, 0.1}, {e, 0, 0}, {0, e, 0});
            float filtered;
            octaveSum(f, tc, 1.0, &filtered, 1, w);
            INFO("edges " << e);
            CHECK(filtered == doctest::Approx(mean).epsilon(1e-6));
        }
    }
}

TEST_CASE("every noise-driven node is finite on hard cases: huge coordinates, zero, huge and NaN differentials") {
    const char* nodes[] = {
        R"({"type": "noise", "mapping": "m"})",
        R"({"type": "fbm", "mapping": "m", "octaves": 64})",
        R"({"type": "wrinkled", "mapping": "m", "roughness": -0.7})",
        R"({"type": "windy", "mapping": "m"})",
        R"({"type": "marble", "mapping": "m", "variation": 1e6})",
        R"({"type": "wood", "mapping": "m"})",
        R"({"type": "rings", "mapping": "m"})",
        R"({"type": "stripes", "axis": "z", "mapping": "m"})",
        R"({"type": "fbm", "mapping": "m", "octaves": 0})",
        R"({"type": "fbm", "mapping": "m", "period": [3, 5, 0]})",
        R"({"type": "fbm", "mapping": "m", "octaves": 64, "aamode": "filter"})",
        R"({"type": "wrinkled", "mapping": "m", "aamode": "filter", "period": [2, 0, 7]})",
        R"({"type": "windy", "mapping": "m", "aamode": "filter"})",
        R"({"type": "marble", "mapping": "m", "aamode": "filter"})",
        R"({"type": "marble", "mapping": "m", "aamode": "adaptive", "variation": 1e6})",
    };
    const char* transforms[] = {R"([])", R"([{"scale": 1e300}])", R"([{"translate": [1e308, -1e308, 1e30]}])",
                                R"([{"scale": 0}])", R"([{"scale": [1e-300, 1, 1e200]}])"};
    for (const char* n : nodes)
        for (const char* t : transforms) {
            auto cg = compile(testing::graphFromText(noiseGraph(n, t)));
            SampleBatch b;
            b.resize(5);
            double ps[5][3] = {{0.3, 0.2, 0}, {1e9, -1e9, 7}, {NAN, 0, 0}, {0, HUGE_VAL, 0}, {1e-300, 0, 0}};
            float ds[5] = {0, 1e-30f, 1e30f, NAN, HUGE_VALF};
            for (int i = 0; i < 5; ++i) {
                b.p.x[i] = ps[i][0];
                b.p.y[i] = ps[i][1];
                b.p.z[i] = ps[i][2];
                b.dpdx.x[i] = b.dpdy.y[i] = ds[i];
                b.dpdx.y[i] = b.dpdx.z[i] = b.dpdy.x[i] = b.dpdy.z[i] = 0;
                b.pixel[i] = i;
                b.hit[i] = 1;
            }
            ProgramScratch s;
            cg->program->eval(b, s);
            ConstChannels out = cg->program->output(s, 0);
            for (int c = 0; c < out.count; ++c)
                for (int i = 0; i < 5; ++i) {
                    INFO(n << " with " << t << ", sample " << i);
                    CHECK(std::isfinite(out.c[c][i]));
                }
        }
}

TEST_CASE("a periodic fbm bake tiles: opposite edges continue each other like neighbouring pixels") {
    for (const char* type : {"fbm", "wrinkled", "noise"}) {
        std::string g = noiseGraph(std::string(R"({"type": ")") + type + R"(", "mapping": "m", "period": [4, 4, 0]})",
                                   R"([{"scale": 4}])", 128, 128);
        auto v = testing::bakeFloat(g);
        const int W = 128, H = 128;
        auto at = [&](int x, int y) { return double(v[size_t(y) * W + x]); };
        double seam = 0, interior = 0;
        for (int y = 0; y < H; ++y) {
            seam += std::abs(at(W - 1, y) - at(0, y));
            interior += std::abs(at(W / 2, y) - at(W / 2 - 1, y));
        }
        for (int x = 0; x < W; ++x) {
            seam += std::abs(at(x, H - 1) - at(x, 0));
            interior += std::abs(at(x, H / 2) - at(x, H / 2 - 1));
        }
        MESSAGE(std::string(type) << ": mean step across the wrap " << seam / (W + H) << ", between interior neighbours "
                     << interior / (W + H));
        CHECK(seam < 1.5 * interior);
        // Without the period the same edges do not meet.
        auto u = testing::bakeFloat(noiseGraph(std::string(R"({"type": ")") + type + R"(", "mapping": "m"})",
                                               R"([{"scale": 4}])", 128, 128));
        double open = 0;
        for (int y = 0; y < H; ++y) open += std::abs(double(u[size_t(y) * W + W - 1]) - u[size_t(y) * W]);
        CHECK(open / H > 3 * (interior / (W + H)));
    }
}

TEST_CASE("seeds give different fbm with the same statistics") {
    auto stats = [](const std::vector<float>& v) {
        double s = 0, s2 = 0;
        for (float x : v) {
            s += x;
            s2 += double(x) * x;
        }
        return std::sqrt(s2 / v.size() - (s / v.size()) * (s / v.size()));
    };
    auto a = testing::bakeFloat(noiseGraph(R"({"type": "fbm", "mapping": "m", "seed": 0})", R"([{"scale": 16}])", 128, 128));
    auto b = testing::bakeFloat(noiseGraph(R"({"type": "fbm", "mapping": "m", "seed": 12345})", R"([{"scale": 16}])", 128, 128));
    CHECK(a != b);
    MESSAGE("fbm sigma: seed 0 " << stats(a) << ", seed 12345 " << stats(b));
    CHECK(stats(b) == doctest::Approx(stats(a)).epsilon(0.15));
}

TEST_CASE("on the windy waves at the horizon, the octave clamp beats none and the octave filter halves the clamp's RMSE") {
    auto scene = [](const char* aamode) {
        return std::string(R"({"version": 1, "resolution": [160, 120],
          "camera": {"type": "perspective", "eye": [0, 0, 1], "look_at": [0, 8, 0.3], "up": [0, 0, 1], "fov": 50},
          "nodes": {"w": {"type": "windy", "aamode": ")") + aamode + R"(",
                          "mapping": {"type": "mapping", "kind": "solid", "transform": [{"scale": 4}]}}},
          "outputs": [{"node": "w", "file": "w.exr", "dtype": "float"}]})";
    };
    auto ref = testing::bakeFloat(scene("clamp"), true, 256);
    double clamp = testing::rmse(testing::bakeFloat(scene("clamp")), ref);
    double none = testing::rmse(testing::bakeFloat(scene("none")), ref);
    double filter = testing::rmse(testing::bakeFloat(scene("filter")), ref);
    MESSAGE("windy waves 160x120, RMSE vs --reference --spp 256: octave clamp " << clamp << ", no clamp " << none
                                                                                << ", octave filter " << filter);
    CHECK(clamp < none);
    CHECK(filter < 0.5 * clamp);  // the issue's bar for the filter
}

TEST_CASE("adaptive marble: one point where its phase is flat (aamode none's bits), well under the clamp's error where not") {
    auto scene = [](const char* aamode, double scale, double variation) {
        return std::string(R"({"version": 1, "resolution": [128, 128], "surface": {"shape": "sphere"},
          "camera": {"type": "perspective", "eye": [2.2, 0.4, 2.2], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 45},
          "nodes": {"m": {"type": "marble", "octaves": 8, "aamode": ")") + aamode + R"(", "scale": )" +
               std::to_string(scale) + R"(, "variation": )" + std::to_string(variation) + R"(,
                          "mapping": {"type": "mapping", "kind": "solid"}}},
          "outputs": [{"node": "m", "file": "m.exr", "dtype": "float"}]})";
    };
    // A phase that changes by ~1e-5 rad across a pixel needs one point: the
    // pixel's centre, unclamped, which is what aamode none evaluates.
    CHECK(testing::bakeFloat(scene("adaptive", 0.001, 0.001)) == testing::bakeFloat(scene("none", 0.001, 0.001)));
    // Fine veins (the bench's marble sphere, at half its resolution): the
    // grid must see what the reference's 256 point samples per pixel see.
    // At 256 x 256 texbake bench gives 0.47× the clamp's RMSE; here pixels
    // are twice as wide and the 4 x 4 cap binds more often (0.51× measured),
    // so the bound is 0.6×, still far from the clamp and from aamode none
    // (0.83× on the bench scene).
    auto ref = testing::bakeFloat(scene("clamp", 12, 1.5), true, 256);
    double clamp = testing::rmse(testing::bakeFloat(scene("clamp", 12, 1.5)), ref);
    double adaptive = testing::rmse(testing::bakeFloat(scene("adaptive", 12, 1.5)), ref);
    MESSAGE("marble sphere 128x128, RMSE vs --reference --spp 256: clamp " << clamp << ", adaptive " << adaptive);
    CHECK(adaptive < 0.6 * clamp);
}

TEST_CASE("noise and fbm gradients are analytic: they equal fine central differences of the same noise") {
    // Independent reference: the symmetric difference (f(p + h) − f(p − h)) / 2h
    // of the noise itself. Its own error at h = 1e-3: h²·f‴/6 ≈ 2e-5 and the
    // float noise's rounding (≈ 1e-6) over 2h ≈ 5e-4, so 2e-3 bounds it.
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> coord(-40, 40);
    for (NoiseVariant variant : {NoiseVariant::Perlin, NoiseVariant::Pbrt}) {
        const NoiseLattice& l = noiseLattice(3, variant);
        for (const NoisePeriod& per : {NoisePeriod{}, NoisePeriod{5, 7, 3}}) {
            double worst = 0;
            for (int k = 0; k < 2000; ++k) {
                const double x = coord(rng), y = coord(rng), z = coord(rng), h = 1e-3;
                const NoiseGradient g = noiseGradient(l, x, y, z, per);
                const double cx = (double(noise(l, x + h, y, z, per)) - noise(l, x - h, y, z, per)) / (2 * h);
                const double cy = (double(noise(l, x, y + h, z, per)) - noise(l, x, y - h, z, per)) / (2 * h);
                const double cz = (double(noise(l, x, y, z + h, per)) - noise(l, x, y, z - h, per)) / (2 * h);
                worst = std::max({worst, std::abs(g.dx - cx), std::abs(g.dy - cy), std::abs(g.dz - cz)});
            }
            MESSAGE("noise gradient vs central difference, largest difference " << worst);
            CHECK(worst < 2e-3);
        }
    }
    // fbm (clamped, with a fractional octave count) and turbulence along a
    // direction: the octave weights depend on the footprint only, which the
    // difference keeps fixed.
    const NoiseLattice& l = noiseLattice(0, NoiseVariant::Perlin);
    for (bool turbulence : {false, true}) {
        OctaveSettings s;
        s.lattice = &l;
        s.turbulence = turbulence;
        const size_t n = 500;
        TexCoord3D tc, plus, minus, along;
        for (auto* t : {&tc, &plus, &minus, &along}) t->resize(n);
        // h = 1e-3: the difference's error is about h²·Σ ωᵏ λᵏ³ f‴ / 6 plus
        // five octaves' float rounding over 2h, a few 1e-3 at the slopes here.
        const double h = 1e-3;
        const double dir[3] = {0.6, -0.3, 0.45};
        for (size_t i = 0; i < n; ++i) {
            const double p[3] = {coord(rng), coord(rng), coord(rng)};
            for (auto* t : {&tc, &plus, &minus}) {
                const double sgn = t == &plus ? 1 : t == &minus ? -1 : 0;
                t->p.x[i] = p[0] + sgn * h * dir[0];
                t->p.y[i] = p[1] + sgn * h * dir[1];
                t->p.z[i] = p[2] + sgn * h * dir[2];
                // A footprint of 2^−5.6: 4.6 octaves, the fifth faded in.
                t->dpdx.x[i] = t->dpdy.y[i] = float(std::exp2(-5.6));
                t->dpdx.y[i] = t->dpdx.z[i] = t->dpdy.x[i] = t->dpdy.z[i] = 0;
            }
            along.dpdx.x[i] = float(dir[0]);
            along.dpdx.y[i] = float(dir[1]);
            along.dpdx.z[i] = float(dir[2]);
            along.dpdy.x[i] = along.dpdy.y[i] = along.dpdy.z[i] = 0;
        }
        std::vector<float> fp(n), fm(n), du(n), dv(n);
        OctaveScratch w;
        octaveSum(s, plus, 1.0, fp.data(), n, w);
        octaveSum(s, minus, 1.0, fm.data(), n, w);
        octaveSumGradient(s, tc, 1.0, along, du.data(), dv.data(), n);
        double worst = 0, scale = 0;
        int compared = 0;
        for (size_t i = 0; i < n; ++i) {
            if (turbulence) {
                // |noise| has a crease where an octave's noise is 0: compare
                // only where no octave is that close to 0 within the step.
                bool smooth = true;
                double lambda = 1;
                for (int k = 0; k < 5; ++k, lambda *= 1.99)
                    smooth = smooth && std::abs(noise(l, tc.p.x[i] * lambda, tc.p.y[i] * lambda, tc.p.z[i] * lambda)) > 0.05;
                if (!smooth) continue;
            }
            const double central = (double(fp[i]) - fm[i]) / (2 * h);
            worst = std::max(worst, std::abs(du[i] - central));
            scale = std::max(scale, std::abs(central));
            CHECK(dv[i] == 0.0f);  // ∂p/∂v was zero
            ++compared;
        }
        MESSAGE(std::string(turbulence ? "turbulence" : "fbm") << " gradient vs central difference over " << compared
                                                  << " points: largest difference " << worst << " (largest slope " << scale << ")");
        CHECK(compared > 100);
        CHECK(worst < 1e-2);
        CHECK(scale > 1);  // the slopes compared are not trivially small
    }
}

// Values from Perlin's reference implementation (Perlin 2002, ImprovedNoise.java),
// as given in pbrt-notes.md: noise(3.14, 42, 7) = 0.13691995878400012 and
// noise(.5, .5, .5) = −0.25; pbrt's variant gives −0.125 at (.5, .5, .5).
TEST_CASE("noise matches Perlin's reference values and pbrt's variant") {
    const NoiseLattice& perlin = noiseLattice(0, NoiseVariant::Perlin);
    const NoiseLattice& pbrt = noiseLattice(0, NoiseVariant::Pbrt);
    CHECK(noise(perlin, 3.14, 42, 7) == doctest::Approx(0.13691995878400012).epsilon(1e-6));
    CHECK(noise(perlin, 0.5, 0.5, 0.5) == doctest::Approx(-0.25).epsilon(1e-6));
    CHECK(noise(pbrt, 0.5, 0.5, 0.5) == doctest::Approx(-0.125).epsilon(1e-6));
    CHECK(noise(pbrt, 3.14, 42, 7) == doctest::Approx(0.13691995878400012).epsilon(1e-6));
    // Zero at lattice points; the permutation really is one.
    CHECK(noise(perlin, 3, -7, 12) == 0);
    bool seen[256] = {};
    for (int i = 0; i < 256; ++i) seen[perlin.perm[i]] = true;
    for (bool s : seen) CHECK(s);
    // Non-finite input gives the documented fallback 0.
    CHECK(noise(perlin, NAN, 1, 2) == 0);
    CHECK(noise(perlin, HUGE_VAL, 1, 2) == 0);
}
