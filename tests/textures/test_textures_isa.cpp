// The textures' per-ISA loops (subsample.inc, cells.inc, the dots' shares) on
// every instruction set against their one-sample formulations.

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

TEST_CASE("the sub-sampling loops give the same bits on every instruction set, and the strata's centres") {
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> d(-3, 3);
    const size_t n = 157;
    texbake::SampleBatch in;
    in.resize(n);
    auto fill3 = [&](auto& a) {
        using T = typename std::remove_reference_t<decltype(a.x)>::value_type;
        for (size_t i = 0; i < n; ++i) a.x[i] = T(d(rng)), a.y[i] = T(d(rng)), a.z[i] = T(d(rng));
    };
    fill3(in.p), fill3(in.nrm), fill3(in.dpdu), fill3(in.dpdv), fill3(in.dndu), fill3(in.dndv), fill3(in.dpdx), fill3(in.dpdy);
    for (size_t i = 0; i < n; ++i) {
        in.u[i] = d(rng), in.v[i] = d(rng);
        in.dudx[i] = float(d(rng)), in.dudy[i] = float(d(rng)), in.dvdx[i] = float(d(rng)), in.dvdy[i] = float(d(rng));
        in.pixel[i] = uint32_t(rng());
        in.hit[i] = uint8_t(i % 5 != 0);
    }
    std::vector<uint8_t> strata(n);
    for (size_t i = 0; i < n; ++i) strata[i] = uint8_t(1 + rng() % 6);
    // Every array of a batch, as bytes.
    auto arrays = [](const texbake::SampleBatch& b) {
        std::vector<std::pair<const void*, size_t>> a;
        auto add3 = [&](const auto& v) {
            for (const auto* c : {&v.x, &v.y, &v.z}) a.push_back({c->data(), c->size() * sizeof((*c)[0])});
        };
        add3(b.p), add3(b.nrm), add3(b.dpdu), add3(b.dpdv), add3(b.dndu), add3(b.dndv), add3(b.dpdx), add3(b.dpdy);
        for (const auto* c : {&b.u, &b.v}) a.push_back({c->data(), c->size() * sizeof(double)});
        for (const auto* c : {&b.dudx, &b.dudy, &b.dvdx, &b.dvdy}) a.push_back({c->data(), c->size() * sizeof(float)});
        a.push_back({b.pixel.data(), b.pixel.size() * sizeof(uint32_t)});
        a.push_back({b.hit.data(), b.hit.size()});
        return a;
    };
    auto same = [&](const texbake::SampleBatch& a, const texbake::SampleBatch& b) {
        if (a.n != b.n) return false;
        const auto x = arrays(a), y = arrays(b);
        for (size_t k = 0; k < x.size(); ++k)
            if (x[k].second != y[k].second || std::memcmp(x[k].first, y[k].first, x[k].second) != 0) return false;
        return true;
    };
    int compared = 0;
    for (int form = 0; form < 3; ++form) {  // uniform 3×3 with weights; per sample, jittered; per sample, centres
        texbake::SampleBatch base;
        std::vector<float> baseWeight;
        for (const char* isa : texbake::isa::kBuildNames) {
            if (!texbake::subsampleKernelsFor(isa)) continue;
            const texbake::SubsampleKernels& k = *texbake::subsampleKernelsFor(isa);
            texbake::SampleBatch out;
            std::vector<float> weight;
            // Sized and keyed as subsampleBatch does it (pattern.cpp).
            size_t total = 0;
            for (size_t i = 0; i < n; ++i) total += form == 0 ? 9 : size_t(strata[i]) * strata[i];
            out.resize(total);
            weight.resize(total);
            std::vector<uint32_t> key(36);
            for (uint32_t j = 0; j < 36; ++j) key[j] = texbake::hash32Key(j, 77u);
            if (form == 0) k.uniform(in, 3, key.data(), out, weight.data());
            else k.perSample(in, strata.data(), form == 1 ? key.data() : nullptr, out);
            INFO(std::string(isa) << ", form " << form);
            if (base.n == 0) {
                base = out;
                baseWeight = weight;
            } else {
                CHECK(same(out, base));
                CHECK(std::memcmp(weight.data(), baseWeight.data(), weight.size() * sizeof(float)) == 0);
            }
            ++compared;
            if (form == 2) {  // the strata's centres
                size_t o = 0, wrong = 0;
                for (size_t i = 0; i < n; ++i) {
                    const int m = strata[i];
                    for (int row = 0; row < m; ++row)
                        for (int col = 0; col < m; ++col, ++o) {
                            const double dx = (col + 0.5) / m - 0.5, dy = (row + 0.5) / m - 0.5;
                            const double u = in.u[i] + dx * in.dudx[i] + dy * in.dudy[i];
                            const double v = in.v[i] + dx * in.dvdx[i] + dy * in.dvdy[i];
                            // (the loops step by 1/m rounded to float: within 1e-7 here)
                            wrong += std::abs(out.u[o] - u) > 1e-6 || std::abs(out.v[o] - v) > 1e-6 ||
                                     out.pixel[o] != in.pixel[i] || out.hit[o] != in.hit[i] ||
                                     std::abs(out.dudx[o] - in.dudx[i] / m) > 1e-6f;
                        }
                }
                CHECK(o == out.n);
                CHECK(wrong == 0);
            }
        }
    }
    CHECK(compared >= 3);  // SSE2 at least, each form
}

TEST_CASE("the checkerboards' inside-one-cell loops agree with floor on every instruction set") {
    // Expected from std::floor directly: a box [x − e, x + e] (e = (|dx| +
    // |dy|)/2) inside one cell on every axis means equal floors at both
    // ends; then the weight is the parity of the floors' sum. Coordinates
    // whose box reaches ±2³⁰, or that are not finite, must be left general.
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> pos(-50, 50), unit(0, 1);
    const size_t n = 2053;  // not a multiple of any vector width
    std::vector<double> p3[3];
    std::vector<float> s2[2], d[6];
    for (auto& v : p3) v.resize(n);
    for (auto& v : s2) v.resize(n);
    for (auto& v : d) v.resize(n);
    const double special[] = {0x1p30 - 0.25, -0x1p30 + 0.25, 0x1p30, 3e9, NAN, INFINITY, -0.0, 1.0, -1.0};
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) {
            p3[k][i] = i % 37 == 0 ? special[(i / 37 + k) % 9] : pos(rng);
            if (i % 5 == 0) p3[k][i] = std::round(p3[k][i]);  // on an edge
        }
        for (int k = 0; k < 2; ++k) s2[k][i] = float(p3[k][i]);
        const double w = std::pow(10.0, -5 + 5 * unit(rng));
        for (auto& v : d) v[i] = float(w * (unit(rng) - 0.5));
    }
    auto expected = [](int axes, const double* x, const float* dx, const float* dy, float& w, unsigned char& g) {
        double sum = 0;
        bool general = false;
        for (int k = 0; k < axes; ++k) {
            const double e = 0.5 * (std::abs(double(dx[k])) + std::abs(double(dy[k])));
            const double lo = x[k] - e, hi = x[k] + e;
            if (!(std::abs(lo) < 0x1p30 && std::abs(hi) < 0x1p30) || std::floor(lo) != std::floor(hi)) general = true;
            else sum += std::floor(lo);
        }
        g = general;
        if (!general) w = float(std::fmod(std::abs(sum), 2.0));
    };
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const CellKernels* k = cellKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<float> w2(n), w3(n);
        std::vector<unsigned char> g2(n), g3(n);
        k->inside2D(s2[0].data(), s2[1].data(), d[0].data(), d[1].data(), d[2].data(), d[3].data(), n, w2.data(),
                    g2.data());
        const double* p[3] = {p3[0].data(), p3[1].data(), p3[2].data()};
        const float* dx[3] = {d[0].data(), d[2].data(), d[4].data()};
        const float* dy[3] = {d[1].data(), d[3].data(), d[5].data()};
        k->inside3D(p, dx, dy, n, w3.data(), g3.data());
        size_t wrong = 0, inside = 0;
        for (size_t i = 0; i < n; ++i) {
            const double x2[2] = {s2[0][i], s2[1][i]}, x3[3] = {p3[0][i], p3[1][i], p3[2][i]};
            const float ex2[2] = {d[0][i], d[2][i]}, ey2[2] = {d[1][i], d[3][i]};
            const float ex3[3] = {d[0][i], d[2][i], d[4][i]}, ey3[3] = {d[1][i], d[3][i], d[5][i]};
            float e2 = -1, e3 = -1;
            unsigned char h2, h3;
            expected(2, x2, ex2, ey2, e2, h2);
            expected(3, x3, ex3, ey3, e3, h3);
            wrong += g2[i] != h2 || (!h2 && w2[i] != e2) || g3[i] != h3 || (!h3 && w3[i] != e3);
            inside += !h2 + !h3;
        }
        CHECK(wrong == 0);
        CHECK(inside > n);  // both outcomes occur
        CHECK(inside < 2 * n - 100);
        ++compared;
    }
    CHECK(compared >= 1);
}

TEST_CASE("the dots' cell loops agree with floor and the period's table on every instruction set") {
    // Expected from std::floor and int64 arithmetic directly: the box
    // [x − e + ½, x + e + ½] (e = (|dx| + |dy|)/2) floored at both ends on
    // each axis; more than three cells on an axis, or an end at or past
    // ±2³⁰, or not finite: whole 1. Three cells on an axis: whole 2 and the
    // spans in keep. Else each of the 2 × 2 cells from (r0, c0) is kept if
    // the box reaches it and its place in the period, (r mod ps, c mod pt),
    // has its bit set. Two periods: the lattice's 256 × 256 (the loops'
    // mask) and 7 × 13 (their division), each with a random table.
    std::mt19937_64 rng(23);
    std::uniform_real_distribution<double> pos(-300, 300), unit(0, 1);
    const size_t n = 2053;  // not a multiple of any vector width
    std::vector<double> x[2], d[4];
    for (auto& v : x) v.resize(n);
    for (auto& v : d) v.resize(n);
    const double special[] = {0x1p30 - 0.75, -0x1p30 + 0.25, 0x1p30, -3e9, NAN, INFINITY, -0.0, 0.5, -0.5};
    for (size_t i = 0; i < n; ++i) {
        for (int k = 0; k < 2; ++k) {
            x[k][i] = i % 37 == k ? special[(i / 37) % 9] : pos(rng);
            if (i % 5 == 0) x[k][i] = std::round(x[k][i]) + 0.5;  // a box end on a cell's edge
        }
        const double w = std::pow(10.0, -4 + 4.8 * unit(rng));  // up to ~6 cells across
        for (auto& v : d) v[i] = w * (unit(rng) - 0.5);
    }
    int compared = 0;
    for (const int32_t period : {256, 0}) {
        const int32_t ps = period ? period : 7, pt = period ? period : 13;
        std::vector<uint32_t> bits(size_t(ps * pt + 31) / 32);
        for (auto& b : bits) b = uint32_t(rng());
        auto dotted = [&](int64_t r, int64_t c) {
            const int64_t i = ((r % ps) + ps) % ps, j = ((c % pt) + pt) % pt, k = j * ps + i;
            return (bits[size_t(k) / 32] >> (k % 32)) & 1;
        };
        for (const char* isa : texbake::isa::kBuildNames) {
            const CellKernels* k = cellKernelsFor(isa);
            if (!k) continue;
            INFO(std::string(isa) << ", period " << ps << " x " << pt);
            std::vector<int32_t> r0(n), c0(n);
            std::vector<unsigned char> keep(n), whole(n);
            k->dotCells(x[0].data(), x[1].data(), d[0].data(), d[1].data(), d[2].data(), d[3].data(), n, bits.data(),
                        ps, pt, r0.data(), c0.data(), keep.data(), whole.data());
            size_t wrong = 0, wholes = 0, threes = 0, kept = 0, two = 0;
            for (size_t i = 0; i < n; ++i) {
                int64_t lo[2], hi[2];
                bool w = false;
                for (int a = 0; a < 2; ++a) {
                    const double e = 0.5 * (std::abs(d[2 * a][i]) + std::abs(d[2 * a + 1][i]));
                    const double l = x[a][i] - e + .5, h = x[a][i] + e + .5;
                    if (!(std::abs(l) < 0x1p30 && std::abs(h) < 0x1p30)) {
                        w = true;
                        continue;
                    }
                    lo[a] = int64_t(std::floor(l));
                    hi[a] = int64_t(std::floor(h));
                    w = w || hi[a] - lo[a] > 2;
                }
                const bool three = !w && (hi[0] - lo[0] == 2 || hi[1] - lo[1] == 2);
                wholes += w;
                threes += three;
                const int expectedWhole = w ? 1 : three ? 2 : 0;
                if (whole[i] != expectedWhole) {
                    ++wrong;
                    continue;
                }
                if (w) continue;
                if (three) {
                    wrong += r0[i] != lo[0] || c0[i] != lo[1] || keep[i] != ((hi[0] - lo[0]) | (hi[1] - lo[1]) << 2);
                    continue;
                }
                int m = 0;
                for (int q = 0; q < 4; ++q) {
                    const int64_t r = lo[0] + (q & 1), c = lo[1] + (q >> 1);
                    if (r <= hi[0] && c <= hi[1] && dotted(r, c)) m |= 1 << q;
                }
                two += hi[0] > lo[0] || hi[1] > lo[1];
                kept += m != 0;
                wrong += r0[i] != lo[0] || c0[i] != lo[1] || keep[i] != m;
            }
            CHECK(wrong == 0);
            CHECK(wholes > 50);  // every outcome occurs
            CHECK(threes > 50);
            CHECK(kept > n / 4);
            CHECK(two > n / 4);
            ++compared;
        }
    }
    CHECK(compared >= 2);
}

TEST_CASE("the dots' share loops give dotShare's bits on every ISA; halfPlaneCoverage is the trapezoid's CDF") {
    // halfPlaneCoverage, written as selects so the loops vectorise, against
    // the trapezoid's distribution written out case by case: the sum of two
    // uniform variables of widths p ≥ q is 0 below −(p + q)/2, rises as a
    // parabola to −(p − q)/2, linearly to (p − q)/2, as a parabola to 1 at
    // (p + q)/2; a box under 10⁻¹² is a step at 0. The same operations, so
    // equal to the bit.
    auto trapezoid = [](double d, double p, double q) {
        if (p < q) std::swap(p, q);
        if (!(p > 1e-12)) return d > 0 ? 1.0 : 0.0;
        const double a1 = 0.5 * (p - q), a2 = 0.5 * (p + q);
        if (d >= a2) return 1.0;
        if (d <= -a2) return 0.0;
        if (std::abs(d) <= a1) return 0.5 + d / p;
        return d > 0 ? 1 - (a2 - d) * (a2 - d) / (2 * p * q) : (d + a2) * (d + a2) / (2 * p * q);
    };
    std::mt19937_64 rng(31);
    std::uniform_real_distribution<double> unit(0, 1), sym(-1, 1);
    size_t differ = 0;
    for (int k = 0; k < 200000; ++k) {
        const double p = k % 7 == 0 ? 0.0 : std::pow(10.0, -14 + 14 * unit(rng));
        const double q = k % 5 == 0 ? 0.0 : unit(rng) * p * 2;
        const double d = k % 11 == 0 ? 0.5 * (p + q) * (k % 2 ? 1 : -1) : 1.2 * (p + q) * sym(rng);
        const double a = halfPlaneCoverage(d, p, q), b = trapezoid(d, p, q);
        differ += std::memcmp(&a, &b, sizeof a) != 0;
    }
    CHECK(differ == 0);
    // The loops against dotShare called here, over pieces of 10⁻⁴ to 1 cell
    // and dots at up to 0.8 cells (outside, inside and on the edge all occur),
    // degenerate pieces (an axis zero, both parallel, a point) and dots
    // centred on the piece's centre.
    const size_t pieces = 997, n = 4099;
    std::vector<double> ps(pieces), pt(pieces), psx(pieces), psy(pieces), ptx(pieces), pty(pieces);
    for (size_t j = 0; j < pieces; ++j) {
        const double w = std::pow(10.0, -4 + 4 * unit(rng));
        ps[j] = 200 * sym(rng), pt[j] = 200 * sym(rng);
        psx[j] = w * sym(rng), psy[j] = w * sym(rng), ptx[j] = w * sym(rng), pty[j] = w * sym(rng);
        if (j % 9 == 1) psy[j] = pty[j] = 0;
        if (j % 9 == 2) psy[j] = 0.5 * psx[j], pty[j] = 0.5 * ptx[j];
        if (j % 9 == 3) psx[j] = psy[j] = ptx[j] = pty[j] = 0;
    }
    std::vector<uint32_t> piece(n);
    std::vector<double> cs(n), ct(n);
    for (size_t i = 0; i < n; ++i) {
        piece[i] = uint32_t(rng() % pieces);
        const double r = i % 13 == 0 ? 0.0 : 0.8 * unit(rng), a = 6.283185307179586 * unit(rng);
        cs[i] = ps[piece[i]] + r * std::cos(a);
        ct[i] = pt[piece[i]] + r * std::sin(a);
    }
    int compared = 0;
    for (const char* isa : texbake::isa::kBuildNames) {
        const CellKernels* k = cellKernelsFor(isa);
        if (!k) continue;
        INFO(std::string(isa));
        std::vector<double> share(n);
        k->dotShares(ps.data(), pt.data(), psx.data(), psy.data(), ptx.data(), pty.data(), piece.data(), cs.data(),
                     ct.data(), n, share.data());
        size_t wrong = 0, sides[3] = {0, 0, 0};
        for (size_t i = 0; i < n; ++i) {
            const uint32_t j = piece[i];
            const double e = dotShare(ps[j], pt[j], psx[j], psy[j], ptx[j], pty[j], cs[i], ct[i]);
            wrong += std::memcmp(&e, &share[i], sizeof e) != 0;
            ++sides[dotSide(ps[j], pt[j], psx[j], psy[j], ptx[j], pty[j], cs[i], ct[i])];
        }
        CHECK(wrong == 0);
        CHECK(sides[kOutside] > 200);
        CHECK(sides[kInside] > 200);
        CHECK(sides[kEdge] > 200);
        ++compared;
    }
    CHECK(compared >= 1);
}
