// The mapping loops (src/mappings/mapping_kernels.inc) on every instruction set
// against Transform and the one-sample mappings.

#include <doctest/doctest.h>

#include <Imath/half.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <type_traits>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <sys/wait.h>
#if defined(__x86_64__)
#include <cpuid.h>
#endif
#include <unistd.h>

#include "core/isa.h"
#include "bake/encode.h"
#include "core/random.h"
#include "core/finite.h"
#include "core/sample_batch.h"
#include "mappings/mapping_kernels.h"
#include "noise/kernels.h"
#include "texbake/bake.h"
#include "textures/cells.h"
#include "textures/dot_share.h"
#include "textures/subsample.h"

using namespace texbake;

TEST_CASE("the solid mapping's transform loops give Transform's bits on every instruction set") {
    // Expected: Transform::applyPoint / applyVector (and finiteOr0 for the
    // differentials), element by element, with a rotated, scaled and
    // translated matrix; points from 1e-300 to 1e300 (products overflow to
    // ±inf, which the differentials turn into 0), NaN, negative zeros.
    const Transform m = Transform::translate({0.25, -3, 7}) * Transform::rotate(30, {1, 1, 0.5}) *
                        Transform::scale({3, 0.5, 1e-3});
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> unit(-1, 1), expo(-300, 300);
    const size_t n = 1031;
    std::vector<double> x(n), y(n), z(n);
    std::vector<float> dx(n), dy(n), dz(n);
    for (size_t i = 0; i < n; ++i) {
        const double s = i % 5 == 0 ? std::pow(10.0, expo(rng)) : 10;
        x[i] = unit(rng) * s, y[i] = unit(rng) * s, z[i] = unit(rng) * s;
        dx[i] = float(unit(rng) * (i % 7 == 0 ? 3e38 : 1)), dy[i] = float(unit(rng)), dz[i] = float(unit(rng));
    }
    x[3] = NAN, y[4] = -0.0, z[5] = INFINITY, dx[6] = NAN, dy[7] = -0.0f;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const MappingKernels* k = mappingKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<double> qx(n), qy(n), qz(n);
        std::vector<float> ox(n), oy(n), oz(n);
        k->points(m.m.data(), x.data(), y.data(), z.data(), n, qx.data(), qy.data(), qz.data());
        k->vectors(m.m.data(), dx.data(), dy.data(), dz.data(), n, ox.data(), oy.data(), oz.data());
        size_t wrong = 0;
        auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
        for (size_t i = 0; i < n; ++i) {
            const Vec3 q = m.applyPoint({x[i], y[i], z[i]}), v = m.applyVector({dx[i], dy[i], dz[i]});
            wrong += !same(q.x, qx[i]) || !same(q.y, qy[i]) || !same(q.z, qz[i]);
            wrong += !same(finiteOr0(v.x), ox[i]) || !same(finiteOr0(v.y), oy[i]) || !same(finiteOr0(v.z), oz[i]);
        }
        CHECK(wrong == 0);
        ++compared;
    }
    CHECK(compared >= 1);
}

TEST_CASE("the spherical and cylindrical mapping loops: the same bits on every instruction set, libm's angles") {
    // Expected, independently of the loops: the angles from long double
    // atan2l, rounded to float (the loops' polynomial atan2 is within 2.2
    // double ulps, so after rounding to float at most one float step off —
    // and the same bits on every instruction set, compared with SSE2's);
    // the derivatives from the documented formulas written out here in
    // double; s NaN exactly where a sample is not finite or on the axis (the
    // caller's samples); the cylinder's zeros there and one period on its axis.
    const Transform m = Transform::translate({0.1, -0.2, 0.3}) * Transform::rotate(25, {1, 2, 0.5}) *
                        Transform::scale({1.5, 0.75, 2});
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> unit(-1, 1);
    const size_t n = 4099;
    std::vector<double> x(n), y(n), z(n);
    std::vector<float> ax(n), ay(n), az(n), bx(n), by(n), bz(n);
    for (size_t i = 0; i < n; ++i) {
        x[i] = unit(rng), y[i] = unit(rng), z[i] = unit(rng);
        if (i % 11 == 0) y[i] = 1e-9 * unit(rng);  // near the seam and the axis
        ax[i] = float(1e-3 * unit(rng)), ay[i] = float(1e-3 * unit(rng)), az[i] = float(1e-3 * unit(rng));
        bx[i] = float(1e-3 * unit(rng)), by[i] = float(1e-3 * unit(rng)), bz[i] = float(1e-3 * unit(rng));
    }
    // Samples the loops leave: not finite (on the axis: below, untransformed).
    x[1] = NAN, y[2] = INFINITY, ax[3] = NAN, bz[4] = -INFINITY;
    auto bits = [](float v) {
        uint32_t u;
        std::memcpy(&u, &v, 4);
        return u;
    };
    constexpr long double kPiL = 3.141592653589793238462643383279502884L;
    std::vector<std::vector<float>> first;
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const MappingKernels* k = mappingKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        for (int kind = 0; kind < 3; ++kind) {  // pbrt spherical, latlong spherical, cylindrical
            INFO("kind " << kind);
            std::vector<float> s(n), t(n), dsdx(n), dsdy(n), dtdx(n), dtdy(n);
            if (kind < 2)
                k->spherical(m.m.data(), x.data(), y.data(), z.data(), ax.data(), ay.data(), az.data(), bx.data(),
                             by.data(), bz.data(), n, kind, s.data(), t.data(), dsdx.data(), dsdy.data(), dtdx.data(),
                             dtdy.data());
            else
                k->cylindrical(m.m.data(), x.data(), y.data(), z.data(), ax.data(), ay.data(), az.data(),
                               bx.data(), by.data(), bz.data(), n, s.data(), t.data(), dsdx.data(), dsdy.data(),
                               dtdx.data(), dtdy.data());
            size_t angleOff = 0, derivOff = 0, specialOff = 0, regular = 0;
            for (size_t i = 0; i < n; ++i) {
                const Vec3 q = m.applyPoint({x[i], y[i], z[i]});
                const Vec3 dx = m.applyVector({ax[i], ay[i], az[i]}), dy = m.applyVector({bx[i], by[i], bz[i]});
                const bool finite = std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) &&
                                    isFinite(dx) && isFinite(dy);
                const double rho2 = q.x * q.x + q.y * q.y;
                auto near = [&](float got, long double want) {
                    const float w = float(want);
                    return got == w || std::nextafter(got, w) == w;
                };
                auto period = [](double d) { return std::isfinite(d) ? float(std::clamp(d, -1.0, 1.0)) : 1.0f; };
                if (kind < 2) {
                    const bool special = !finite || !(rho2 > 0);
                    specialOff += special != std::isnan(s[i]);
                    if (special) continue;
                    ++regular;
                    const double rho = std::sqrt(rho2), r2 = rho2 + q.z * q.z;
                    const long double theta = atan2l(rho, q.z) / kPiL;
                    long double phi = atan2l(q.y, q.x);
                    if (phi < 0) phi += 2 * kPiL;
                    phi /= 2 * kPiL;
                    auto dTheta = [&](const Vec3& d) {
                        return finiteOr0((q.z * ((q.x * d.x + q.y * d.y) / rho) - rho * d.z) / r2 *
                                         (1 / 3.14159265358979323846));
                    };
                    auto dPhi = [&](const Vec3& d) {
                        return period((q.x * d.y - q.y * d.x) / rho2 * (1 / (2 * 3.14159265358979323846)));
                    };
                    const float wdsdx = kind ? dPhi(dx) : dTheta(dx), wdsdy = kind ? dPhi(dy) : dTheta(dy);
                    const float wdtdx = kind ? -dTheta(dx) : dPhi(dx), wdtdy = kind ? -dTheta(dy) : dPhi(dy);
                    angleOff += kind ? !near(s[i], phi) || !near(t[i], 1 - (long double)float(theta))
                                     : !near(s[i], theta) || !near(t[i], phi);
                    derivOff += bits(dsdx[i]) != bits(wdsdx) || bits(dsdy[i]) != bits(wdsdy) ||
                                bits(dtdx[i]) != bits(wdtdx) || bits(dtdy[i]) != bits(wdtdy);
                } else if (!finite) {
                    specialOff += s[i] != 0 || t[i] != 0 || dsdx[i] != 0 || dsdy[i] != 0 || dtdx[i] != 0 ||
                                  dtdy[i] != 0;
                } else {
                    ++regular;
                    const long double ang = (kPiL + atan2l(q.y, q.x)) / (2 * kPiL);
                    auto dAng = [&](const Vec3& d) {
                        return period(rho2 > 0 ? (q.x * d.y - q.y * d.x) / rho2 * (1 / (2 * 3.14159265358979323846))
                                               : HUGE_VAL);
                    };
                    angleOff += !near(s[i], ang) || t[i] != float(q.z);
                    derivOff += bits(dsdx[i]) != bits(dAng(dx)) || bits(dsdy[i]) != bits(dAng(dy)) ||
                                dtdx[i] != float(dx.z) || dtdy[i] != float(dy.z);
                }
            }
            CHECK(regular > n - 20);
            CHECK(angleOff == 0);
            CHECK(derivOff == 0);
            CHECK(specialOff == 0);
            // On the axis (identity transform): the sphere's loop leaves the
            // samples (s NaN); the cylinder's angle derivatives are one period.
            {
                const double id[12] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
                const double px[2] = {0, -0.0}, py[2] = {0, 0}, pz[2] = {0.5, -2};
                const float d1[2] = {1e-3f, -2e-3f}, d0[2] = {0, 0};
                float o[6][2];
                if (kind < 2) {
                    k->spherical(id, px, py, pz, d1, d0, d1, d0, d1, d0, 2, kind, o[0], o[1], o[2], o[3], o[4], o[5]);
                    CHECK(std::isnan(o[0][0]));
                    CHECK(std::isnan(o[0][1]));
                } else {
                    k->cylindrical(id, px, py, pz, d1, d0, d1, d0, d1, d0, 2, o[0], o[1], o[2], o[3], o[4], o[5]);
                    for (int j = 0; j < 2; ++j) {
                        CHECK(o[2][j] == 1);
                        CHECK(o[3][j] == 1);
                        CHECK(o[1][j] == float(pz[j]));
                        CHECK(o[4][j] == d1[j]);
                    }
                }
            }
            // Every instruction set: SSE2's bits.
            std::vector<float> all;
            for (auto* v : {&s, &t, &dsdx, &dsdy, &dtdx, &dtdy}) all.insert(all.end(), v->begin(), v->end());
            if (int(first.size()) <= kind) {
                first.push_back(all);
            } else {
                size_t differ = 0;
                for (size_t j = 0; j < all.size(); ++j) differ += bits(all[j]) != bits(first[size_t(kind)][j]);
                CHECK(differ == 0);
            }
        }
        ++compared;
    }
    CHECK(compared >= 1);
}
