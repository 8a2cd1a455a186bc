#pragma once
// The sphere's and the cylinder's closed forms (Surface::at and the angles
// of a hit), inline so that the camera's loops, compiled per instruction
// set, vectorise them. sin, cos and atan2 come from core/trig.h: the
// per-sample code (Surface::at, its checked forms) and the loops (the
// unchecked forms, on arguments they cover) give the same bits.

#include <algorithm>

#include "core/trig.h"
#include "texbake/scene.h"

namespace texbake::curved {

// Internal linkage in every file that includes this (the per-ISA loops
// among them): a copy the compiler does not inline stays that file's own,
// so a function built with AVX-512 flags can never be linked in for a
// caller in the baseline build (test: check_isa_objects.sh).
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A sin-and-cos of the angle: trig::sinCosD (any argument) or
/// trig::sinCosFast (finite, |x| ≤ 1e6).
using SinCos = void (*)(double, double&, double&);

/// The sphere of radius r at (u, v): φ = 2πu, θ = π(1 − v).
template <SinCos kSinCos>
inline void sphereAt(double r, double u, double v, SurfacePoint& s) {
    const double phi = 2 * kPi * u, theta = kPi * (1 - v);
    double st, ct, sp, cp;
    kSinCos(theta, st, ct);
    kSinCos(phi, sp, cp);
    s.n = {st * cp, st * sp, ct};
    s.p = s.n * r;
    s.dpdu = Vec3{-st * sp, st * cp, 0} * (2 * kPi * r);
    // dp/dv = dp/dθ · dθ/dv with dθ/dv = −π.
    s.dpdv = Vec3{ct * cp, ct * sp, -st} * (-kPi * r);
    // n = p / r on the sphere.
    s.dndu = s.dpdu * (1 / r);
    s.dndv = s.dpdv * (1 / r);
}

/// The cylinder of radius r from zmin to zmax at (u, v): φ = 2πu.
template <SinCos kSinCos>
inline void cylinderAt(double r, double zmin, double zmax, double u, double v, SurfacePoint& s) {
    const double phi = 2 * kPi * u;
    double sp, cp;
    kSinCos(phi, sp, cp);
    s.p = {r * cp, r * sp, zmin + v * (zmax - zmin)};
    s.n = {cp, sp, 0};
    s.dpdu = Vec3{-r * sp, r * cp, 0} * (2 * kPi);
    s.dpdv = {0, 0, zmax - zmin};
    // n = (x, y, 0) / r: turns with u, constant along v.
    s.dndu = s.dpdu * (1 / r);
    s.dndv = {0, 0, 0};
}

/// u of a hit at (x, y): the angle φ = atan2(y, x) in [0, 2π), over 2π
/// (x, y finite for atan2Fast; atan2D takes any).
inline double uFromFast(double x, double y) {
    const double phi = trig::atan2Fast(y, x);
    return (phi < 0 ? phi + 2 * kPi : phi) / (2 * kPi);
}
inline double uFrom(double x, double y) {
    const double phi = trig::atan2D(y, x);
    return (phi < 0 ? phi + 2 * kPi : phi) / (2 * kPi);
}

/// v of a hit on the sphere at height z: 1 − θ/π, θ = acos(z/r) (clamped:
/// z/r rounds past ±1 at the poles).
inline double sphereV(double z, double r) { return 1 - trig::acosFast(std::clamp(z / r, -1.0, 1.0)) / kPi; }

/// v of a hit on the cylinder at height z: (z − zmin)/(zmax − zmin), 0 on a
/// flat one (whose division the inner select keeps defined in a loop that
/// computes every lane).
inline double cylinderV(double z, double zmin, double zmax) {
    return zmax != zmin ? (z - zmin) / (zmax != zmin ? zmax - zmin : 1.0) : 0.0;
}

}  // namespace

}  // namespace texbake::curved
