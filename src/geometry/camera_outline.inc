// The outlines of camera.inc's surfaces across a sample's footprint square:
// the plane's horizon (planeCoverage) and the sphere's and cylinder's
// outlines (curvedCoverage). Included by camera.inc inside its per-ISA
// namespace, after the hit loops it uses (curvedRoot, ChunkPoints); not a
// unit of its own.

/// The plane's horizon across each sample's footprint square. The ray from
/// raster (x, y) meets the plane z = 0 in front of the eye where h = −ez·dz
/// > 0 (t = −ez/dz > 0), and dz = fz + rz·sx + uz·sy is affine in (x, y): the
/// square's covered share is a half-plane's, halfPlaneCoverage of h at the
/// centre over the widths of h's changes along the square's two sides. A
/// sample whose centre misses but whose square does not moves along h's
/// gradient to h = half the square's largest h, onto the plane (its texture
/// there, as far away as the horizon, is what the covered part holds); the
/// others keep their positions and so their bits. Returns how many samples'
/// squares the horizon crosses; x, y are filled only when some do.
size_t planeCoverage(const CameraFrame& c, const double* rx, const double* ry, const double* h, size_t m,
                     double footprint, double* x, double* y, float* coverage, bool& moved) {
    // h = −ez·(fz + rz·sx + uz·sy) with sx = (2x/W − 1)·kx, sy = (1 − 2y/H)·ky:
    // its changes along the square's sides.
    const double ax = -c.ez * c.rz * (2 * c.kx / c.W), ay = -c.ez * c.uz * (-2 * c.ky / c.H);
    const double p = std::abs(ax * footprint), q = std::abs(ay * footprint), reach = 0.5 * (p + q);
    size_t across = 0;
    for (size_t i = 0; i < m; ++i) {
        coverage[i] = h[i] >= reach ? 1.0f : 0.0f;  // wholly on one side (0 also where h is not finite)
        across += h[i] < reach && h[i] > -reach;
    }
    moved = false;
    if (!across) return 0;
    const double g2 = ax * ax + ay * ay;
    for (size_t i = 0; i < m; ++i) {
        x[i] = rx[i];
        y[i] = ry[i];
        if (!(h[i] < reach && h[i] > -reach)) continue;
        // Shares within 1e-6 of 0 or 1 are taken as such: a pixel the horizon
        // only grazes keeps its sample as it is.
        const double share = halfPlaneCoverage(h[i], p, q);
        coverage[i] = share < 1e-6 ? 0.0f : (share > 1 - 1e-6 ? 1.0f : float(share));
        if (h[i] <= 0 && g2 > 0 && coverage[i] > 0) {
            const double lambda = (0.5 * (h[i] + reach) - h[i]) / g2;
            x[i] = rx[i] + lambda * ax;
            y[i] = ry[i] + lambda * ay;
            moved = true;
        }
    }
    return across;
}

/// Sub-rays per axis over an outline pixel's square (kOutlineGrid² in all):
/// the share within 1/8 (docs/performance.md has the measured choice of 8).
constexpr int kOutlineGrid = 8;

/// A quadratic function of the raster offset (δx, δy) from a pixel's centre:
/// its value, gradient and (constant) second derivatives there.
struct Quadratic {
    double q, qx, qy, qxx, qxy, qyy;
    /// Its largest change over the square |δx|, |δy| ≤ h, exactly bounded
    /// (the Taylor expansion of a quadratic ends at its second term): the
    /// linear part and the curved part apart.
    double slope(double h) const { return (std::abs(qx) + std::abs(qy)) * h; }
    double curve(double h) const { return 0.5 * (std::abs(qxx) + 2 * std::abs(qxy) + std::abs(qyy)) * h * h; }
    /// Whether its zero set may cross the square (a relative margin for the
    /// rounding of q itself).
    bool mayCross(double h, double scale) const { return std::abs(q) <= (slope(h) + curve(h)) * (1 + 1e-9) + 1e-12 * scale; }
};

/// |A + B·δx + C·δy|² − k·(a + b·δx + c·δy)² for 3-vectors A, B, C (the
/// third components zero for 2D), as a Quadratic.
inline Quadratic squaredMinus(const double* A, const double* B, const double* C, double k, double a, double b, double c) {
    auto dot = [](const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
    return {dot(A, A) - k * a * a,          2 * dot(A, B) - 2 * k * a * b, 2 * dot(A, C) - 2 * k * a * c,
            2 * dot(B, B) - 2 * k * b * b,  2 * dot(B, C) - 2 * k * b * c, 2 * dot(C, C) - 2 * k * c * c};
}

/// The sphere's or the cylinder's outline across each sample's footprint
/// square. The outline lies on conics of the image, each the zero set of a
/// quadratic function of the raster position: the sphere's silhouette and
/// the cylinder's sides where the discriminant D of the ray's quadratic is 0
/// (D = b² − 4·a·c, b and a built from the direction, affine in the raster
/// position), the cylinder's end circles where |e_xy·d_z + d_xy·(z_end − e_z)|²
/// = r²·d_z² (the ray meets the end's plane on the circle). A square that no
/// conic may cross (Quadratic::mayCross, an exact bound) is as point-sampled:
/// no extra ray, its bits as before. One the silhouette or a side alone
/// crosses, nearly straight over it (the curved part of D under 2% of its
/// linear part) and on the side its centre says, is a half-plane across the
/// square: halfPlaneCoverage of D over D's changes along the square's sides
/// (core/coverage.h), as the plane's horizon. The others (the ends, corners,
/// high curvature, a sphere under a few pixels) are shot with kOutlineGrid²
/// stratified sub-rays, each met with the surface as curvedHits meets it
/// (curvedRoot): the share is their hit fraction, within 1/kOutlineGrid of
/// the exact one. A sample whose centre misses but whose square does not
/// moves onto the covered part: half-way (in D) to the square's farthest
/// covered corner for a half-plane, else to the hitting sub-ray nearest its
/// centre; its texture there is what the covered part holds. Returns how
/// many squares the outline crosses; x, y are filled only when some do.
template <bool kSphere>
size_t curvedCoverage(const CameraFrame& c, const Surface& surf, const double* rx, const double* ry,
                      const ChunkRays& rays, const uint8_t* hit, size_t m, double footprint, double* x, double* y,
                      float* coverage, bool& moved) {
    const double rad = surf.radius, zlo = std::min(surf.zmin, surf.zmax), zhi = std::max(surf.zmin, surf.zmax);
    const double h = 0.5 * footprint;
    // The direction d = f + r·sx + u·sy changes by dX per pixel right and dY per pixel down.
    const double gx = 2 * c.kx / c.W, gy = -2 * c.ky / c.H;
    const double dX[3] = {c.rx * gx, c.ry * gx, c.rz * gx}, dY[3] = {c.ux * gy, c.uy * gy, c.uz * gy};
    // D/4 = (e·d)² − |d|²·cq, with the 2D vectors for the cylinder's side:
    // its second derivatives are the frame's constants, its value and slope
    // per sample (so the loop below is plain arithmetic that vectorises).
    const double e3[3] = {c.ex, c.ey, kSphere ? c.ez : 0.0};
    const double X3[3] = {dX[0], dX[1], kSphere ? dX[2] : 0.0}, Y3[3] = {dY[0], dY[1], kSphere ? dY[2] : 0.0};
    const double cq = e3[0] * e3[0] + e3[1] * e3[1] + e3[2] * e3[2] - rad * rad;
    const double eX = e3[0] * X3[0] + e3[1] * X3[1] + e3[2] * X3[2], eY = e3[0] * Y3[0] + e3[1] * Y3[1] + e3[2] * Y3[2];
    const double XX = X3[0] * X3[0] + X3[1] * X3[1] + X3[2] * X3[2], YY = Y3[0] * Y3[0] + Y3[1] * Y3[1] + Y3[2] * Y3[2];
    const double XY = X3[0] * Y3[0] + X3[1] * Y3[1] + X3[2] * Y3[2];
    const double dCurve =
        Quadratic{0, 0, 0, 2 * eX * eX - 2 * XX * cq, 2 * eX * eY - 2 * XY * cq, 2 * eY * eY - 2 * YY * cq}.curve(h);
    // The end circles: P = e_xy·d_z + d_xy·k (k = z_end − e_z) and d_z are
    // affine; E = |P|² − r²·d_z², whose second derivatives are constants.
    double endK[2] = {zlo - c.ez, zhi - c.ez}, endCurve[2], endB[2][2], endC[2][2];
    for (int e = 0; e < 2; ++e) {
        const double k = endK[e];
        const double B[3] = {c.ex * dX[2] + dX[0] * k, c.ey * dX[2] + dX[1] * k, 0};
        const double C[3] = {c.ex * dY[2] + dY[0] * k, c.ey * dY[2] + dY[1] * k, 0};
        const double A0[3] = {0, 0, 0};
        endCurve[e] = squaredMinus(A0, B, C, rad * rad, 0, dX[2], dY[2]).curve(h);
        endB[e][0] = B[0], endB[e][1] = B[1], endC[e][0] = C[0], endC[e][1] = C[1];
    }
    const double r2 = rad * rad;
    // The conics' second derivatives (constants of the frame), for the
    // groups' bounds below: D's, and each end circle's E.
    const double dxx = 2 * eX * eX - 2 * XX * cq, dxy = 2 * eX * eY - 2 * XY * cq, dyy = 2 * eY * eY - 2 * YY * cq;
    double exx[2], exy[2], eyy[2];
    for (int e = 0; e < 2; ++e) {
        const double* B = endB[e];
        const double* C = endC[e];
        exx[e] = 2 * (B[0] * B[0] + B[1] * B[1]) - 2 * r2 * dX[2] * dX[2];
        exy[e] = 2 * (B[0] * C[0] + B[1] * C[1]) - 2 * r2 * dX[2] * dY[2];
        eyy[e] = 2 * (C[0] * C[0] + C[1] * C[1]) - 2 * r2 * dY[2] * dY[2];
    }
    const double nX = std::sqrt(XX), nY = std::sqrt(YY);
    const double nB[2] = {std::sqrt(endB[0][0] * endB[0][0] + endB[0][1] * endB[0][1]),
                          std::sqrt(endB[1][0] * endB[1][0] + endB[1][1] * endB[1][1])};
    const double nC[2] = {std::sqrt(endC[0][0] * endC[0][0] + endC[0][1] * endC[0][1]),
                          std::sqrt(endC[1][0] * endC[1][0] + endC[1][1] * endC[1][1])};
    // Whether each conic may cross the bounding box of the squares of
    // samples i0 to i1: the same exact bound of a quadratic over a rectangle,
    // from the box's centre with half-widths wx, wy. A conic it rules out is
    // ruled out for each square inside (|q(p)| − bound_p ≥ |q(c)| − bound_box
    // for every square about p within the box, as the Taylor expansion
    // shows), so the per-sample test below would say the same of every such
    // sample: the margins (the relative 1e-6, and 1e-9 of an upper bound of
    // the terms' size over the box) keep that true in rounded arithmetic.
    auto boxMayCross = [&](size_t i0, size_t i1, bool& side, bool& end0, bool& end1) {
        double x0 = rx[i0], x1 = rx[i0], y0 = ry[i0], y1 = ry[i0];
        for (size_t i = i0 + 1; i < i1; ++i) {
            x0 = std::min(x0, rx[i]), x1 = std::max(x1, rx[i]);
            y0 = std::min(y0, ry[i]), y1 = std::max(y1, ry[i]);
        }
        const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
        const double wx = 0.5 * (x1 - x0) + h, wy = 0.5 * (y1 - y0) + h;
        auto curveOver = [wx, wy](double qxx, double qxy, double qyy) {
            return 0.5 * (std::abs(qxx) * wx * wx + 2 * std::abs(qxy) * wx * wy + std::abs(qyy) * wy * wy);
        };
        double d0, d1, d2;
        direction(c, (2 * cx / c.W - 1) * c.kx, (1 - 2 * cy / c.H) * c.ky, d0, d1, d2);
        const double dz = kSphere ? d2 : 0.0;
        const double ed = e3[0] * d0 + e3[1] * d1 + e3[2] * dz, dd = d0 * d0 + d1 * d1 + dz * dz;
        const double dXd = d0 * X3[0] + d1 * X3[1] + dz * X3[2], dYd = d0 * Y3[0] + d1 * Y3[1] + dz * Y3[2];
        const double q = ed * ed - dd * cq;
        const double bound = std::abs(2 * ed * eX - 2 * dXd * cq) * wx + std::abs(2 * ed * eY - 2 * dYd * cq) * wy +
                             curveOver(dxx, dxy, dyy);
        const double edMax = std::abs(ed) + std::abs(eX) * wx + std::abs(eY) * wy;
        const double dMax = std::sqrt(dd) + nX * wx + nY * wy;
        side = side && !(std::abs(q) > bound * (1 + 1e-6) + 1e-9 * (edMax * edMax + dMax * dMax * std::abs(cq)));
        for (int e = 0; e < 2 && !kSphere; ++e) {
            bool& end = e == 0 ? end0 : end1;
            if (!end) continue;
            const double k = endK[e];
            const double A0 = c.ex * d2 + d0 * k, A1 = c.ey * d2 + d1 * k;
            const double E = A0 * A0 + A1 * A1 - r2 * d2 * d2;
            const double Ex = 2 * (A0 * endB[e][0] + A1 * endB[e][1]) - 2 * r2 * d2 * dX[2];
            const double Ey = 2 * (A0 * endC[e][0] + A1 * endC[e][1]) - 2 * r2 * d2 * dY[2];
            const double eb = std::abs(Ex) * wx + std::abs(Ey) * wy + curveOver(exx[e], exy[e], eyy[e]);
            const double aMax = std::sqrt(A0 * A0 + A1 * A1) + nB[e] * wx + nC[e] * wy;
            const double zMax = std::abs(d2) + std::abs(dX[2]) * wx + std::abs(dY[2]) * wy;
            end = !(std::abs(E) > eb * (1 + 1e-6) + 1e-9 * (aMax * aMax + r2 * zMax * zMax));
        }
    };
    // The whole chunk first, then each group of kGroup samples, for the
    // conics the chunk did not rule out: most chunks and groups are far from
    // the outline and skip the per-sample test; the coverage is the same,
    // bit for bit.
    bool chunkSide = true, chunkEnd0 = !kSphere, chunkEnd1 = !kSphere;
    boxMayCross(0, m, chunkSide, chunkEnd0, chunkEnd1);
    moved = false;
    if (!chunkSide && !chunkEnd0 && !chunkEnd1) {
        for (size_t i = 0; i < m; ++i) coverage[i] = hit[i] ? 1.0f : 0.0f;
        return 0;
    }
    constexpr size_t kGroup = 8;
    // How an outline sample's share is found (straight[i]).
    enum : uint8_t { kGrid, kHalfPlane, kMissed, kEnd0, kEnd1 };
    uint8_t near[kChunk], straight[kChunk];
    size_t anyNear = 0;
    for (size_t i0 = 0; i0 < m; i0 += kGroup) {
        const size_t i1 = std::min(m, i0 + kGroup);
        bool ts = chunkSide, t0 = chunkEnd0, t1 = chunkEnd1;
        boxMayCross(i0, i1, ts, t0, t1);
        if (!ts && !t0 && !t1) {
            for (size_t i = i0; i < i1; ++i) near[i] = 0, straight[i] = kGrid;
            continue;
        }
        for (size_t i = i0; i < i1; ++i) {
            double d0, d1, d2;
            direction(c, rays.sx0[i], rays.sy0[i], d0, d1, d2);
            const double dz = kSphere ? d2 : 0.0;
            const double ed = e3[0] * d0 + e3[1] * d1 + e3[2] * dz, dd = d0 * d0 + d1 * d1 + dz * dz;
            const double dXd = d0 * X3[0] + d1 * X3[1] + dz * X3[2], dYd = d0 * Y3[0] + d1 * Y3[1] + dz * Y3[2];
            const double q = ed * ed - dd * cq;
            const double slope = (std::abs(2 * ed * eX - 2 * dXd * cq) + std::abs(2 * ed * eY - 2 * dYd * cq)) * h;
            const bool side =
                ts && std::abs(q) <= (slope + dCurve) * (1 + 1e-9) + 1e-12 * (ed * ed + std::abs(dd * cq));
            bool ends = false;
            int endNear[2] = {0, 0}, endFlat[2] = {0, 0};
            for (int e = 0; e < 2 && !kSphere; ++e) {
                const double k = endK[e];
                const double A0 = c.ex * d2 + d0 * k, A1 = c.ey * d2 + d1 * k;
                const double E = A0 * A0 + A1 * A1 - r2 * d2 * d2;
                const double Ex = 2 * (A0 * endB[e][0] + A1 * endB[e][1]) - 2 * r2 * d2 * dX[2];
                const double Ey = 2 * (A0 * endC[e][0] + A1 * endC[e][1]) - 2 * r2 * d2 * dY[2];
                const double endSlope = (std::abs(Ex) + std::abs(Ey)) * h;
                endNear[e] = (e == 0 ? t0 : t1) && std::abs(E) <= (endSlope + endCurve[e]) * (1 + 1e-9) +
                                                                  1e-12 * (A0 * A0 + A1 * A1 + r2 * d2 * d2);
                endFlat[e] = endCurve[e] <= 0.02 * endSlope;
                ends |= bool(endNear[e]);
            }
            near[i] = side || ends;
            // One end's circle alone, nearly straight: its half-plane
            // (kEnd0, kEnd1), whichever side the centre is on.
            const bool end0 = !side && endNear[0] && !endNear[1] && endFlat[0];
            const bool end1 = !side && endNear[1] && !endNear[0] && endFlat[1];
            // The silhouette or a side alone, nearly straight: a half-plane
            // (kHalfPlane) where the centre's status is its side's; where the
            // centre misses on the D ≥ 0 side (a ray past the cylinder's end,
            // or one meeting the sphere behind the eye) both sides miss, as
            // the status changes only across the conics (kMissed).
            const bool single = side && !ends && dCurve <= 0.02 * slope;
            straight[i] = end0   ? kEnd0
                          : end1   ? kEnd1
                          : !single ? kGrid
                          : bool(hit[i]) == (q >= 0) ? kHalfPlane
                          : !hit[i]  ? kMissed
                                     : kGrid;
            anyNear += near[i];
        }
    }
    for (size_t i = 0; i < m; ++i) coverage[i] = hit[i] ? 1.0f : 0.0f;
    if (!anyNear) return 0;
    size_t across = 0;
    for (size_t i = 0; i < m; ++i) {
        x[i] = rx[i];
        y[i] = ry[i];
        if (!near[i] || straight[i] == kMissed) continue;
        if (straight[i] == kHalfPlane) {
            double d0, d1, d2;
            direction(c, rays.sx0[i], rays.sy0[i], d0, d1, d2);
            const double dz = kSphere ? d2 : 0.0;
            const double ed = e3[0] * d0 + e3[1] * d1 + e3[2] * dz, dd = d0 * d0 + d1 * d1 + dz * dz;
            const double dXd = d0 * X3[0] + d1 * X3[1] + dz * X3[2], dYd = d0 * Y3[0] + d1 * Y3[1] + dz * Y3[2];
            const Quadratic D{ed * ed - dd * cq, 2 * ed * eX - 2 * dXd * cq, 2 * ed * eY - 2 * dYd * cq, 0, 0, 0};
            const double p = std::abs(D.qx) * footprint, q = std::abs(D.qy) * footprint, reach = 0.5 * (p + q);
            const double share = halfPlaneCoverage(D.q, p, q);
            const float cov = share < 1e-6 ? 0.0f : (share > 1 - 1e-6 ? 1.0f : float(share));
            if (cov == 0 || cov == 1) continue;  // wholly on one side: as point-sampled
            bool ok = true;
            double mx = rx[i], my = ry[i];
            if (!hit[i]) {  // onto the covered side, half-way in D to the farthest covered corner
                const double g2 = D.qx * D.qx + D.qy * D.qy, lambda = (0.5 * (D.q + reach) - D.q) / g2;
                mx = rx[i] + lambda * D.qx;
                my = ry[i] + lambda * D.qy;
                double dx, dy, dz, t;
                ok = g2 > 0 && curvedRoot<kSphere>(c, rad, zlo, zhi, (2 * mx / c.W - 1) * c.kx,
                                                   (1 - 2 * my / c.H) * c.ky, dx, dy, dz, t);
            }
            if (ok) {
                ++across;
                coverage[i] = cov;
                if (!hit[i]) x[i] = mx, y[i] = my, moved = true;
                continue;
            }
            // The covered side's point misses too (past the cylinder's end):
            // both sides miss, as point-sampled.
            if (D.qx * D.qx + D.qy * D.qy > 0) continue;
        }
        if (!kSphere && (straight[i] == kEnd0 || straight[i] == kEnd1)) {
            // The hit status changes only across the conics, so on each side
            // of the one crossing this square it is constant: the centre's
            // on its side, and on the other side that of a point half-way
            // (in E) to the farthest corner there. Where they differ the
            // share is the hit side's; a centre that misses moves to that
            // point, which hits.
            const int e = straight[i] == kEnd0 ? 0 : 1;
            double d0, d1, d2;
            direction(c, rays.sx0[i], rays.sy0[i], d0, d1, d2);
            const double k = endK[e];
            const double A0 = c.ex * d2 + d0 * k, A1 = c.ey * d2 + d1 * k;
            const double E = A0 * A0 + A1 * A1 - r2 * d2 * d2;
            const double Ex = 2 * (A0 * endB[e][0] + A1 * endB[e][1]) - 2 * r2 * d2 * dX[2];
            const double Ey = 2 * (A0 * endC[e][0] + A1 * endC[e][1]) - 2 * r2 * d2 * dY[2];
            const double p = std::abs(Ex) * footprint, q = std::abs(Ey) * footprint, reach = 0.5 * (p + q);
            const double g2 = Ex * Ex + Ey * Ey;
            const double positive = halfPlaneCoverage(E, p, q);  // the share where E > 0
            if (!(g2 > 0) || positive < 1e-6 || positive > 1 - 1e-6) continue;  // as point-sampled
            const double farther = E > 0 ? E - reach : E + reach;  // the other side's farthest corner
            const double lambda = (0.5 * farther - E) / g2;
            const double mx = rx[i] + lambda * Ex, my = ry[i] + lambda * Ey;
            double dx, dy, dz, t;
            const bool other = curvedRoot<kSphere>(c, rad, zlo, zhi, (2 * mx / c.W - 1) * c.kx,
                                                   (1 - 2 * my / c.H) * c.ky, dx, dy, dz, t);
            if (other == bool(hit[i])) continue;  // the same on both sides: as point-sampled
            const double share = bool(hit[i]) == (E > 0) ? positive : 1 - positive;
            const float cov = share < 1e-6 ? 0.0f : (share > 1 - 1e-6 ? 1.0f : float(share));
            if (cov == 0 || cov == 1) continue;
            ++across;
            coverage[i] = cov;
            if (!hit[i]) x[i] = mx, y[i] = my, moved = true;
            continue;
        }
        // Every sub-ray's hit first, in a loop of plain arithmetic that
        // vectorises; then the count and the nearest hit.
        constexpr int all = kOutlineGrid * kOutlineGrid;
        uint8_t subHit[all];
        for (int s = 0; s < all; ++s) {
            const double px = rx[i] + ((s % kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            const double py = ry[i] + ((s / kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            double dx, dy, dz, t;
            subHit[s] = curvedRoot<kSphere>(c, rad, zlo, zhi, (2 * px / c.W - 1) * c.kx, (1 - 2 * py / c.H) * c.ky, dx,
                                            dy, dz, t);
        }
        int count = 0;
        double best = HUGE_VAL, bx = rx[i], by = ry[i];
        for (int s = 0; s < all; ++s) {
            if (!subHit[s]) continue;
            ++count;
            const double ox = ((s % kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            const double oy = ((s / kOutlineGrid + 0.5) / kOutlineGrid - 0.5) * footprint;
            const double d2 = ox * ox + oy * oy;
            if (d2 < best) best = d2, bx = rx[i] + ox, by = ry[i] + oy;
        }
        if (count == 0 || count == all) continue;  // wholly on one side: as point-sampled
        ++across;
        coverage[i] = float(double(count) / all);
        if (!hit[i]) {
            x[i] = bx;
            y[i] = by;
            moved = true;
        }
    }
    return across;
}
