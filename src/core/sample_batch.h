#pragma once
// Structure-of-arrays batches of surface samples and texture coordinates.
// Every node evaluates a whole batch per call, so dispatch costs vanish and
// loops over the arrays vectorise.

#include <cstddef>
#include <cstdint>
#include <vector>

namespace texbake {

/// Three parallel arrays: the SoA form of an array of 3-vectors.
template <typename T>
struct Vec3Array {
    std::vector<T> x, y, z;
    void resize(size_t n) { x.resize(n); y.resize(n); z.resize(n); }
};

/// The differential geometry of N surface samples, as pbrt's SurfaceInteraction
/// holds it for one. Positions and (u, v) are double so that textures far from
/// the origin keep their precision; partial derivatives are float.
struct SampleBatch {
    size_t n = 0;
    Vec3Array<double> p;      ///< surface point
    Vec3Array<float> nrm;     ///< unit surface normal
    Vec3Array<float> dpdu, dpdv;
    Vec3Array<float> dndu, dndv;  ///< change of the unit normal with u and v (0 on the plane)
    Vec3Array<float> dpdx, dpdy;  ///< change of p one pixel over in x and y
    std::vector<double> u, v;
    std::vector<float> dudx, dudy, dvdx, dvdy;
    /// The sample's pixel's share on the surface (the coverage node): below 1
    /// where the outline or the horizon crosses the pixel, 1 elsewhere on it.
    std::vector<float> coverage;
    /// Global pixel index (y * width + x of the full image) the sample belongs
    /// to: the seed of every per-pixel random choice, so that results never
    /// depend on tiles or threads.
    std::vector<uint32_t> pixel;
    /// 0 where a camera ray missed the surface (the pixel gets `background`).
    std::vector<uint8_t> hit;

    void resize(size_t count);
};

/// The fields of a batch a node reads, as bits (TextureNode::reads,
/// Mapping::reads): geometry fills only what the program's nodes read
/// (Program::reads). `n`, `pixel` and `hit` are always filled.
enum SampleField : unsigned {
    kFieldP = 1u << 0,       ///< p
    kFieldNormal = 1u << 1,  ///< nrm
    kFieldDpduv = 1u << 2,   ///< dpdu, dpdv
    kFieldDnduv = 1u << 3,   ///< dndu, dndv
    kFieldDpdxy = 1u << 4,   ///< dpdx, dpdy
    kFieldUV = 1u << 5,      ///< u, v
    kFieldDuvdxy = 1u << 6,  ///< dudx, dudy, dvdx, dvdy
    kFieldCoverage = 1u << 7,  ///< coverage
    kAllFields = (1u << 8) - 1,
};

/// Fills every field of `b` outside `reads` with quiet NaN (pixel and hit,
/// which every bake fills, are left alone), so a node that reads a field it
/// did not declare gives different values: the check of the declarations
/// (tests bake with it on, see setPoisonUnreadFields).
void poisonUnreadFields(SampleBatch& b, unsigned reads);
/// Process-wide, off by default: the bake poisons what its program does not
/// read (poisonUnreadFields) after generating each batch. For tests.
void setPoisonUnreadFields(bool on);
bool poisonUnreadFieldsOn();

/// Calls f(a's array, b's array) for every per-sample array of two batches
/// (each component of the 3-vector ones on its own): the one list of a
/// batch's fields, for the code that copies samples between batches.
/// `fields`: only the arrays of these SampleField bits (pixel and hit always).
template <typename A, typename B, typename F>
void forEachArray(A& a, B& b, F&& f, unsigned fields = kAllFields) {
    auto f3 = [&](auto& x, auto& y) {
        f(x.x, y.x);
        f(x.y, y.y);
        f(x.z, y.z);
    };
    if (fields & kFieldP) f3(a.p, b.p);
    if (fields & kFieldNormal) f3(a.nrm, b.nrm);
    if (fields & kFieldDpduv) {
        f3(a.dpdu, b.dpdu);
        f3(a.dpdv, b.dpdv);
    }
    if (fields & kFieldDnduv) {
        f3(a.dndu, b.dndu);
        f3(a.dndv, b.dndv);
    }
    if (fields & kFieldDpdxy) {
        f3(a.dpdx, b.dpdx);
        f3(a.dpdy, b.dpdy);
    }
    if (fields & kFieldUV) {
        f(a.u, b.u);
        f(a.v, b.v);
    }
    if (fields & kFieldDuvdxy) {
        f(a.dudx, b.dudx);
        f(a.dudy, b.dudy);
        f(a.dvdx, b.dvdx);
        f(a.dvdy, b.dvdy);
    }
    if (fields & kFieldCoverage) f(a.coverage, b.coverage);
    f(a.pixel, b.pixel);
    f(a.hit, b.hit);
}

/// Output of a 2D mapping: (s, t) and the four screen-space derivatives.
struct TexCoord2D {
    std::vector<float> s, t, dsdx, dsdy, dtdx, dtdy;
    void resize(size_t n) {
        s.resize(n); t.resize(n); dsdx.resize(n); dsdy.resize(n); dtdx.resize(n); dtdy.resize(n);
    }
};

/// Output of a 3D mapping: a texture-space point (double) and its differentials.
struct TexCoord3D {
    Vec3Array<double> p;
    Vec3Array<float> dpdx, dpdy;
    void resize(size_t n) { p.resize(n); dpdx.resize(n); dpdy.resize(n); }
};

}  // namespace texbake
