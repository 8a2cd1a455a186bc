// The five mappings of docs/format.md. Every derivative is the analytic
// Jacobian of the mapping applied to the surface differentials; none is a
// finite difference. Non-finite inputs map to (0, 0) with zero derivatives.

#include <algorithm>
#include <cmath>

#include "core/finite.h"
#include "core/trig.h"
#include "graph/builder.h"
#include "mappings/mapping_kernels.h"
#include "mappings/angles.h"
#include "mappings/mapping.h"

namespace texbake {

Transform parseTransform(const nlohmann::json& steps);

namespace {

class UVMapping final : public Mapping {
  public:
    UVMapping(double su, double sv, double du, double dv) : su_(su), sv_(sv), du_(du), dv_(dv) {}
    bool is3D() const override { return false; }
    unsigned reads() const override { return kFieldUV | kFieldDuvdxy; }
    void map2D(const SampleBatch& b, TexCoord2D& tc) const override {
        tc.resize(b.n);
        for (size_t i = 0; i < b.n; ++i) {
            tc.s[i] = finiteOr0(su_ * b.u[i] + du_);
            tc.t[i] = finiteOr0(sv_ * b.v[i] + dv_);
            tc.dsdx[i] = finiteOr0(su_ * b.dudx[i]);
            tc.dsdy[i] = finiteOr0(su_ * b.dudy[i]);
            tc.dtdx[i] = finiteOr0(sv_ * b.dvdx[i]);
            tc.dtdy[i] = finiteOr0(sv_ * b.dvdy[i]);
        }
    }

  private:
    double su_, sv_, du_, dv_;
};

/// Texture-space point and differentials of sample i under `m`.
struct Mapped {
    Vec3 q, dx, dy;
};
inline Mapped applyTransform(const Transform& m, const SampleBatch& b, size_t i) {
    Vec3 p{b.p.x[i], b.p.y[i], b.p.z[i]};
    Vec3 dx{b.dpdx.x[i], b.dpdx.y[i], b.dpdx.z[i]};
    Vec3 dy{b.dpdy.x[i], b.dpdy.y[i], b.dpdy.z[i]};
    return {m.applyPoint(p), m.applyVector(dx), m.applyVector(dy)};
}

enum class SphericalLayout { Pbrt, LatLong };

class SphericalMapping final : public Mapping {
  public:
    bool differentialsLinear() const override { return false; }
    /// `latlong`: longitude on s, latitude on t (north pole at t = 1, the
    /// image's top row), as equirectangular images are stored; otherwise
    /// pbrt's (θ/π, φ/2π).
    SphericalMapping(Transform t, bool latlong) : textureFromSurface_(t), latlong_(latlong) {}
    bool is3D() const override { return false; }
    unsigned reads() const override { return kFieldP | kFieldDpdxy; }
    void map2D(const SampleBatch& b, TexCoord2D& tc) const override {
        tc.resize(b.n);
        // Every sample in one loop built per instruction set (mapping_kernels.inc);
        // the few it leaves (not finite, or on the axis: s is NaN) one at a time here,
        // from the same formulas.
        mappingKernels().spherical(textureFromSurface_.m.data(), b.p.x.data(), b.p.y.data(), b.p.z.data(),
                                  b.dpdx.x.data(), b.dpdx.y.data(), b.dpdx.z.data(), b.dpdy.x.data(),
                                  b.dpdy.y.data(), b.dpdy.z.data(), b.n, latlong_ ? 1 : 0, tc.s.data(), tc.t.data(),
                                  tc.dsdx.data(), tc.dsdy.data(), tc.dtdx.data(), tc.dtdy.data());
        for (size_t i = 0; i < b.n; ++i)
            if (tc.s[i] != tc.s[i]) mapOne(b, i, tc);  // NaN: a sample the loop leaves
    }

  private:
    /// Sample i alone: zeros where it is not finite; on the axis (ρ = 0) dρ
    /// is the length of the xy step. Elsewhere the same formulas as the loop.
    void mapOne(const SampleBatch& b, size_t i, TexCoord2D& tc) const {
        Mapped m = applyTransform(textureFromSurface_, b, i);
        const Vec3& q = m.q;
        double rho2 = q.x * q.x + q.y * q.y, r2 = rho2 + q.z * q.z, rho = std::sqrt(rho2);
        if (!(r2 > 0) || !std::isfinite(r2) || !isFinite(m.dx) || !isFinite(m.dy)) {
            tc.s[i] = tc.t[i] = tc.dsdx[i] = tc.dsdy[i] = tc.dtdx[i] = tc.dtdy[i] = 0;
            return;
        }
        double theta = trig::atan2D(rho, q.z), phi = trig::atan2D(q.y, q.x);
        if (phi < 0) phi += 2 * kPi;
        tc.s[i] = float(theta * kInvPi);
        tc.t[i] = float(phi * kInv2Pi);
        // θ = atan2(ρ, z): dθ = (z dρ − ρ dz) / r², dρ = (x dx + y dy) / ρ.
        auto dTheta = [&](const Vec3& d) {
            double drho = rho > 0 ? (q.x * d.x + q.y * d.y) / rho : std::hypot(d.x, d.y);
            return (q.z * drho - rho * d.z) / r2 * kInvPi;
        };
        tc.dsdx[i] = finiteOr0(dTheta(m.dx));
        tc.dsdy[i] = finiteOr0(dTheta(m.dy));
        tc.dtdx[i] = clampPeriod(dAngle(q.x, q.y, rho2, m.dx.x, m.dx.y));
        tc.dtdy[i] = clampPeriod(dAngle(q.x, q.y, rho2, m.dy.x, m.dy.y));
        if (latlong_) {
            // (s, t) = (φ/2π, 1 − θ/π): pbrt's t, and 1 − pbrt's s.
            const float s = tc.s[i], dsdx = tc.dsdx[i], dsdy = tc.dsdy[i];
            tc.s[i] = tc.t[i];
            tc.dsdx[i] = tc.dtdx[i];
            tc.dsdy[i] = tc.dtdy[i];
            tc.t[i] = float(1 - double(s));
            tc.dtdx[i] = -dsdx;
            tc.dtdy[i] = -dsdy;
        }
    }

  private:
    Transform textureFromSurface_;
    bool latlong_;
};

class CylindricalMapping final : public Mapping {
  public:
    bool differentialsLinear() const override { return false; }
    explicit CylindricalMapping(Transform t) : textureFromSurface_(t) {}
    bool is3D() const override { return false; }
    unsigned reads() const override { return kFieldP | kFieldDpdxy; }
    void map2D(const SampleBatch& b, TexCoord2D& tc) const override {
        tc.resize(b.n);
        // s = (π + atan2(y, x))/2π, t = z, in one loop built per instruction
        // set (mapping_kernels.inc): zeros where not finite, the angle's derivative
        // clamped to one period (and one period on the axis).
        mappingKernels().cylindrical(textureFromSurface_.m.data(), b.p.x.data(), b.p.y.data(), b.p.z.data(),
                                    b.dpdx.x.data(), b.dpdx.y.data(), b.dpdx.z.data(), b.dpdy.x.data(),
                                    b.dpdy.y.data(), b.dpdy.z.data(), b.n, tc.s.data(), tc.t.data(), tc.dsdx.data(),
                                    tc.dsdy.data(), tc.dtdx.data(), tc.dtdy.data());
    }

  private:
    Transform textureFromSurface_;
};

class PlanarMapping final : public Mapping {
  public:
    PlanarMapping(Vec3 v1, Vec3 v2, double du, double dv) : v1_(v1), v2_(v2), du_(du), dv_(dv) {}
    bool is3D() const override { return false; }
    unsigned reads() const override { return kFieldP | kFieldDpdxy; }
    void map2D(const SampleBatch& b, TexCoord2D& tc) const override {
        tc.resize(b.n);
        for (size_t i = 0; i < b.n; ++i) {
            Vec3 p{b.p.x[i], b.p.y[i], b.p.z[i]};
            Vec3 dx{b.dpdx.x[i], b.dpdx.y[i], b.dpdx.z[i]};
            Vec3 dy{b.dpdy.x[i], b.dpdy.y[i], b.dpdy.z[i]};
            tc.s[i] = finiteOr0(du_ + dot(p, v1_));
            tc.t[i] = finiteOr0(dv_ + dot(p, v2_));
            tc.dsdx[i] = finiteOr0(dot(dx, v1_));
            tc.dsdy[i] = finiteOr0(dot(dy, v1_));
            tc.dtdx[i] = finiteOr0(dot(dx, v2_));
            tc.dtdy[i] = finiteOr0(dot(dy, v2_));
        }
    }

  private:
    Vec3 v1_, v2_;
    double du_, dv_;
};

class SolidMapping final : public Mapping {
  public:
    explicit SolidMapping(Transform t) : textureFromSurface_(t) {}
    bool is3D() const override { return true; }
    unsigned reads() const override { return kFieldP | kFieldDpdxy; }
    const Transform* affine3D() const override { return &textureFromSurface_; }
    void map3D(const SampleBatch& b, TexCoord3D& tc) const override {
        tc.resize(b.n);
        // applyTransform, one array at a time, in loops built per instruction
        // set (mappings/mapping_kernels.h). Points stay double: far from the origin the
        // lattice split needs it.
        const MappingKernels& k = mappingKernels();
        const double* m = textureFromSurface_.m.data();
        k.points(m, b.p.x.data(), b.p.y.data(), b.p.z.data(), b.n, tc.p.x.data(), tc.p.y.data(), tc.p.z.data());
        k.vectors(m, b.dpdx.x.data(), b.dpdx.y.data(), b.dpdx.z.data(), b.n, tc.dpdx.x.data(), tc.dpdx.y.data(),
                  tc.dpdx.z.data());
        k.vectors(m, b.dpdy.x.data(), b.dpdy.y.data(), b.dpdy.z.data(), b.n, tc.dpdy.x.data(), tc.dpdy.y.data(),
                  tc.dpdy.z.data());
    }

  private:
    Transform textureFromSurface_;
};

ParamSpec transformParam() {
    return {"transform", ParamKind::Transform, nlohmann::json::array(),
            "steps applied in order to the surface point: translate, scale, rotate, matrix"};
}

}  // namespace

void registerMappings(Registry& r) {
    using K = ParamKind;
    r.add({"uv", true, "s = uscale·u + udelta, t = vscale·v + vdelta", "2D",
           {{"uscale", K::Float, 1, "scale of u"},
            {"vscale", K::Float, 1, "scale of v"},
            {"udelta", K::Float, 0, "offset added to s"},
            {"vdelta", K::Float, 0, "offset added to t"}},
           nullptr,
           [](NodeBuilder& b) -> std::shared_ptr<const Mapping> {
               return std::make_shared<UVMapping>(b.number("uscale"), b.number("vscale"), b.number("udelta"),
                                                  b.number("vdelta"));
           }});
    r.add({"spherical", true,
           "(θ/π, φ/2π) of the transformed point (pbrt), or with layout latlong (φ/2π, 1 − θ/π), as "
           "equirectangular images are stored; derivatives analytic, finite at the poles (angle derivatives "
           "clamped to one period)",
           "2D",
           {transformParam(),
            enumParam<SphericalLayout>("layout", "pbrt",
                                       "pbrt: θ (polar angle) on s, φ on t; latlong: longitude φ on s, latitude "
                                       "on t (north pole at the image's top)",
                                       {{"pbrt", SphericalLayout::Pbrt}, {"latlong", SphericalLayout::LatLong}})},
           nullptr,
           [](NodeBuilder& b) -> std::shared_ptr<const Mapping> {
               return std::make_shared<SphericalMapping>(b.transform("transform"), b.choiceAs<SphericalLayout>("layout") == SphericalLayout::LatLong);
           }});
    r.add({"cylindrical", true, "((π + atan2(y, x))/2π, z) of the transformed point", "2D", {transformParam()},
           nullptr,
           [](NodeBuilder& b) -> std::shared_ptr<const Mapping> {
               return std::make_shared<CylindricalMapping>(b.transform("transform"));
           }});
    r.add({"planar", true, "s = udelta + p·v1, t = vdelta + p·v2", "2D",
           {{"v1", K::Vec3, {1, 0, 0}, "direction of s"},
            {"v2", K::Vec3, {0, 1, 0}, "direction of t"},
            {"udelta", K::Float, 0, "offset added to s"},
            {"vdelta", K::Float, 0, "offset added to t"}},
           nullptr,
           [](NodeBuilder& b) -> std::shared_ptr<const Mapping> {
               return std::make_shared<PlanarMapping>(b.vec3("v1"), b.vec3("v2"), b.number("udelta"),
                                                      b.number("vdelta"));
           }});
    r.add({"solid", true, "3D: the transformed point with its differentials", "3D", {transformParam()}, nullptr,
           [](NodeBuilder& b) -> std::shared_ptr<const Mapping> {
               return std::make_shared<SolidMapping>(b.transform("transform"));
           }});
}

}  // namespace texbake
