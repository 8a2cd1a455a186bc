// The covered share of outline pixels (the coverage node), against brute
// force: each pixel's square shot with 256 × 256 rays in double, each ray
// met with the sphere or the open cylinder by the textbook quadratic written
// out here (|e + t·d|² = r², or x² + y² = r² with zmin ≤ z ≤ zmax, t > 0)
// — not texbake's curvedRoot. The camera model is the documented one
// (docs/format.md: direction = forward + right·sx + up·sy, sx = (2x/W − 1)·kx,
// sy = (1 − 2y/H)·ky, fov vertical unless the image is taller than wide).
// And the sum of the sphere's shares against the area of its projected
// ellipse, in closed form from the silhouette's conic.

#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <sstream>

#include "helpers.h"
#include "texbake/probe.h"

namespace {

struct View {
    double ex, ey, ez, lx, ly, lz, fov;
};

struct Frame {
    double e[3], f[3], r[3], u[3], kx, ky, W, H;
};

void normalize(double* v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int k = 0; k < 3; ++k) v[k] /= n;
}

Frame frameOf(const View& v, int W, int H) {
    Frame c{};
    c.e[0] = v.ex, c.e[1] = v.ey, c.e[2] = v.ez;
    c.f[0] = v.lx - v.ex, c.f[1] = v.ly - v.ey, c.f[2] = v.lz - v.ez;
    normalize(c.f);
    const double up[3] = {0, 0, 1};
    c.r[0] = c.f[1] * up[2] - c.f[2] * up[1], c.r[1] = c.f[2] * up[0] - c.f[0] * up[2], c.r[2] = c.f[0] * up[1] - c.f[1] * up[0];
    normalize(c.r);
    c.u[0] = c.r[1] * c.f[2] - c.r[2] * c.f[1], c.u[1] = c.r[2] * c.f[0] - c.r[0] * c.f[2], c.u[2] = c.r[0] * c.f[1] - c.r[1] * c.f[0];
    const double t = std::tan(v.fov * M_PI / 360);
    c.W = W, c.H = H;
    c.kx = t * std::max(double(W) / H, 1.0);
    c.ky = t * std::max(double(H) / W, 1.0);
    return c;
}

/// Does the ray through raster (x, y) meet the sphere (cylinder = false) or the open cylinder?
bool meets(const Frame& c, double x, double y, bool cylinder, double rad, double zmin, double zmax) {
    const double sx = (2 * x / c.W - 1) * c.kx, sy = (1 - 2 * y / c.H) * c.ky;
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = c.f[k] + c.r[k] * sx + c.u[k] * sy;
    const int dims = cylinder ? 2 : 3;
    double a = 0, b = 0, cc = -rad * rad;
    for (int k = 0; k < dims; ++k) a += d[k] * d[k], b += 2 * c.e[k] * d[k], cc += c.e[k] * c.e[k];
    const double disc = b * b - 4 * a * cc;
    if (disc < 0 || a == 0) return false;
    const double t0 = (-b - std::sqrt(disc)) / (2 * a), t1 = (-b + std::sqrt(disc)) / (2 * a);
    for (double t : {t0, t1}) {
        if (t <= 0) continue;
        if (!cylinder) return true;
        const double z = c.e[2] + t * d[2];
        if (z >= zmin && z <= zmax) return true;
    }
    return false;
}

double bruteShare(const Frame& c, int px, int py, bool cylinder, double rad, double zmin, double zmax, int n) {
    int count = 0;
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) count += meets(c, px + (i + 0.5) / n, py + (j + 0.5) / n, cylinder, rad, zmin, zmax);
    return double(count) / (double(n) * n);
}

std::string graphOf(const View& v, int W, int H, bool cylinder, double rad, double zmin, double zmax) {
    std::ostringstream s;
    s.precision(17);
    s << R"({"version": 1, "resolution": [)" << W << ", " << H << "], ";
    if (cylinder) s << R"("surface": {"shape": "cylinder", "radius": )" << rad << R"(, "zmin": )" << zmin << R"(, "zmax": )" << zmax << "}, ";
    else s << R"("surface": {"shape": "sphere", "radius": )" << rad << "}, ";
    s << R"("camera": {"type": "perspective", "eye": [)" << v.ex << ", " << v.ey << ", " << v.ez << R"(], "look_at": [)" << v.lx
      << ", " << v.ly << ", " << v.lz << R"(], "up": [0, 0, 1], "fov": )" << v.fov << "}, "
      << R"("nodes": {"c": {"type": "coverage"}}, "outputs": [{"node": "c", "file": "c.exr", "dtype": "float"}]})";
    return s.str();
}

struct Errors {
    double worst = 0, sum = 0;
    size_t outline = 0, checked = 0;
};

/// Every pixel's share against brute force: 64² rays everywhere, 256² where
/// either says the outline crosses.
Errors compare(const View& v, int W, int H, bool cylinder, double rad, double zmin, double zmax) {
    const std::string g = graphOf(v, W, H, cylinder, rad, zmin, zmax);
    const std::vector<float> cov = testing::bakeFloat(g);
    const Frame c = frameOf(v, W, H);
    Errors e;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const double got = cov[size_t(y) * W + x];
            REQUIRE(std::isfinite(got));
            REQUIRE(got >= 0);
            REQUIRE(got <= 1);
            double want = bruteShare(c, x, y, cylinder, rad, zmin, zmax, 64);
            const bool edge = (want > 0 && want < 1) || (got > 0 && got < 1);
            if (edge) want = bruteShare(c, x, y, cylinder, rad, zmin, zmax, 256);
            const double err = std::abs(got - want);
            INFO("pixel " << x << ", " << y << ": " << got << " against " << want << " (" << g << ")");
            // The 8 × 8 sub-rays (or the half-plane where the outline is
            // nearly straight): within 1/8 of the exact share (an edge across
            // a square moves at most one row or column of them), and a pixel
            // the bound does not flag is wholly on one side.
            CHECK(err <= 1.0 / 8 + 1e-3);
            e.worst = std::max(e.worst, err);
            ++e.checked;
            if (edge) {
                e.sum += err;
                ++e.outline;
            }
        }
    return e;
}

}  // namespace

TEST_CASE("outline coverage of the sphere and the cylinder against 256x256 rays per pixel, over random cameras") {
    std::mt19937_64 rng(20261224);
    std::uniform_real_distribution<double> U(-1, 1);
    Errors all;
    size_t views = 0;
    auto add = [&](const Errors& e) {
        all.worst = std::max(all.worst, e.worst);
        all.sum += e.sum;
        all.outline += e.outline;
        all.checked += e.checked;
        ++views;
    };
    // Random views of each shape from 2.2 to 6 radii away.
    for (int k = 0; k < 6; ++k) {
        const bool cylinder = k % 2;
        const double dist = 2.2 + 3.8 * (0.5 + 0.5 * U(rng));
        double dir[3] = {U(rng), U(rng), 0.8 * U(rng)};
        normalize(dir);
        const View v{dist * dir[0], dist * dir[1], dist * dir[2], 0.1 * U(rng), 0.1 * U(rng), 0.1 * U(rng), 30 + 20 * (0.5 + 0.5 * U(rng))};
        add(compare(v, 40, 30, cylinder, 1, -1.2, 1.2));
    }
    // Hard cases: grazing along the cylinder (its open end and the far wall
    // seen through it), a camera near the sphere, the poles from above, a
    // sphere of under a pixel, a tall image.
    add(compare({0.3, -0.2, 4, 0, 0, 0, 40}, 40, 30, true, 1, -1, 1));       // into the open end
    add(compare({2.5, 0.1, 0.05, 0, 0, 0, 45}, 40, 30, true, 0.7, -1, 1));    // side on, the ends edge-on
    add(compare({0, -1.15, 0.2, 0, 0, 0, 90}, 40, 30, false, 1, 0, 0));      // near the surface
    add(compare({0.01, 0.02, 5, 0, 0, 0, 30}, 30, 30, false, 1, 0, 0));      // the pole
    add(compare({0, -40, 0, 0.013, 0, 0.02, 4}, 20, 16, false, 0.02, 0, 0)); // a sphere under a pixel
    add(compare({3, 1, 0.5, 0, 0, 0, 40}, 24, 40, false, 1, 0, 0));          // taller than wide
    MESSAGE(views << " views, " << all.checked << " pixels, " << all.outline << " on the outline: mean error there "
                  << all.sum / double(std::max<size_t>(1, all.outline)) << ", worst " << all.worst);
    CHECK(all.outline > 500);
    // On average far inside the bound: an edge's sub-ray rounding averages out.
    CHECK(all.sum / double(all.outline) < 0.02);
}

TEST_CASE("the sphere's shares add up to the area of its projected ellipse") {
    // The silhouette is the conic D(sx, sy) = (e·d)² − |d|²(|e|² − r²) = 0
    // with d = f + r·sx + u·sy: D = A sx² + B sx sy + C sy² + D' sx + E sy + F.
    // The area enclosed (an ellipse when the sphere is in front of the eye):
    // π·|det M| / (AC − B²/4)^{3/2} with M the conic's symmetric 3 × 3
    // matrix; in raster pixels, times W/(2 kx) · H/(2 ky).
    for (const View v : {View{2.6, -2.2, 1.6, 0, 0, 0, 40}, View{0.5, -3.5, 0.8, 0.2, 0, 0.1, 35}, View{-4, 1, -2, 0, 0.3, 0, 30}}) {
        const int W = 96, H = 72;
        const double rad = 1;
        const Frame c = frameOf(v, W, H);
        const double e2 = c.e[0] * c.e[0] + c.e[1] * c.e[1] + c.e[2] * c.e[2], k = e2 - rad * rad;
        auto dot = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
        const double ef = dot(c.e, c.f), er = dot(c.e, c.r), eu = dot(c.e, c.u);
        // (e·d)² − k|d|² with d = f + r sx + u sy (r, u, f orthonormal).
        const double A = er * er - k, Cq = eu * eu - k, B = 2 * er * eu;
        const double D = 2 * ef * er, E = 2 * ef * eu, F = ef * ef - k;
        const double M[3][3] = {{A, B / 2, D / 2}, {B / 2, Cq, E / 2}, {D / 2, E / 2, F}};
        const double det = M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                           M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
        const double areaS = M_PI * std::abs(det) / std::pow(A * Cq - B * B / 4, 1.5);
        const double areaPx = areaS * (W / (2 * c.kx)) * (H / (2 * c.ky));
        const std::vector<float> cov = testing::bakeFloat(graphOf(v, W, H, false, rad, 0, 0));
        double sum = 0;
        for (float x : cov) sum += x;
        INFO("view from " << v.ex << ", " << v.ey << ", " << v.ez << ": shares " << sum << ", ellipse " << areaPx);
        REQUIRE(areaPx > 200);
        // Each outline pixel within 1/8 and the errors mostly cancelling:
        // well within a quarter of a pixel per 10 outline pixels.
        CHECK(std::abs(sum - areaPx) < 0.002 * areaPx + 1);
    }
}

TEST_CASE("outline shares and their blend are the same for any thread count and region") {
    const std::string g = R"({"version": 1, "resolution": [64, 48], "surface": {"shape": "cylinder", "radius": 0.8},
        "camera": {"type": "perspective", "eye": [2.5, -2.5, 1.5], "look_at": [0, 0, 0], "up": [0, 0, 1], "fov": 50},
        "background": [0.2, 0.3, 0.4],
        "nodes": {"w": {"type": "checkerboard", "mapping": {"type": "mapping", "kind": "uv", "uscale": 8, "vscale": 4}}},
        "outputs": [{"node": "w", "file": "w.exr", "dtype": "float"}]})";
    const std::vector<float> one = testing::bakeFloat(g, false, 64, 1);
    for (int threads : {2, 3, 8})
        for (int tile : {8, 13, 64}) {
            INFO(threads << " threads, tiles of " << tile);
            CHECK(testing::bakeFloat(g, false, 64, threads, nullptr, tile) == one);
        }
}

TEST_CASE("the cylinder's end circles, large in the image, against 256x256 rays per pixel") {
    // Close to an open end, whose rim is an ellipse tens of pixels across:
    // nearly straight over each pixel it crosses, so its half-plane serves
    // (the status on its two sides from the centre and one more ray), and
    // away from the sides within the half-plane's error, not the sub-rays'
    // 1/8. Expected values: the brute-force rays of compare().
    Errors all;
    for (const View v : {View{0.4, -2.6, 2.2, 0, 0, 1, 40}, View{-1.8, 1.2, -2.4, 0, 0, -1, 50},
                         View{0.2, 0.3, 3.2, 0, 0, 0, 35}}) {
        const Errors e = compare(v, 64, 48, true, 1, -1, 1);
        MESSAGE(e.outline << " outline pixels: mean error " << e.sum / double(std::max<size_t>(1, e.outline))
                          << ", worst " << e.worst);
        all.worst = std::max(all.worst, e.worst);
        all.sum += e.sum;
        all.outline += e.outline;
    }
    CHECK(all.outline > 300);
    CHECK(all.sum / double(all.outline) < 0.01);
    CHECK(all.worst < 0.125);
}
