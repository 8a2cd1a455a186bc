// The sub-sampling loops (textures/subsample.h), built once per
// instruction set (texbake_isa_family in CMakeLists.txt; flags from
// cmake/texbakeIsa.cmake). Plain loops over the batch's arrays, which the
// compiler vectorises for the build's instruction set; no library calls
// and nothing that is not inlined, so no function of another build's flags
// can stand in for one of these.

#include "core/random.h"
#include "core/sample_batch.h"
#include "textures/gaussian.h"
#include "textures/subsample.h"

namespace texbake {
namespace TEXBAKE_KERNEL_NS {
namespace {

/// `strataOf(i)` strata per axis in sample i, its sub-samples contiguous in
/// sample order; `weight` may be null, `key` is null for stratum centres.
template <typename StrataOf>
void subsample(const SampleBatch& in, StrataOf strataOf, const uint32_t* key, SampleBatch& out, float* weight) {
    const bool jitter = key != nullptr;
    // Field by field, so each loop is a plain stream the compiler vectorises
    // (one sample's 30 fields at a time was a quarter of a 4×4 bake). First
    // each sub-sample's offset (dx, dy) in the pixel, held in out.u/out.v
    // until the moved values replace them, and its Gaussian weight.
    // Stratum j = row·strata + column, walked as rows and columns (no
    // integer division per sub-sample); the jitter's hash32(pixel, j, salt)
    // is hash32(pixel ^ key[j]), key[j] = hash32Key(j, salt).
    double* ou = out.u.data();
    double* ov = out.v.data();
    for (size_t i = 0, o = 0; i < in.n; ++i) {
        const uint32_t strata = uint32_t(strataOf(i));
        const float inv = 1.0f / float(strata);
        const uint32_t pixel = in.pixel[i];
        for (uint32_t row = 0, j = 0; row < strata; ++row)
            for (uint32_t col = 0; col < strata; ++col, ++j, ++o) {
                const uint32_t h = jitter ? hash32(pixel ^ key[j]) : 0;
                const float jx = jitter ? unitFloat(h) : 0.5f, jy = jitter ? unitFloat(hash32(h)) : 0.5f;
                const double dx = (double(col) + jx) * inv - 0.5;
                const double dy = (double(row) + jy) * inv - 0.5;
                if (weight) weight[o] = -2.0f * float(dx * dx + dy * dy);
                ou[o] = dx;
                ov[o] = dy;
            }
    }
    const size_t total = out.n;
    if (weight)  // the Gaussian weights, in a loop of their own that vectorises
        for (size_t o = 0; o < total; ++o) weight[o] = gaussianExp(weight[o]);
    // The fields a sub-sample keeps from its sample.
    auto spread = [&](const auto* src, auto* dst) {
        for (size_t i = 0, o = 0; i < in.n; ++i) {
            const size_t k = size_t(strataOf(i)) * strataOf(i);
            const auto v = src[i];
            for (const size_t end = o + k; o < end; ++o) dst[o] = v;
        }
    };
    const Vec3Array<float>* keep[] = {&in.nrm, &in.dpdu, &in.dpdv, &in.dndu, &in.dndv};
    Vec3Array<float>* kept[] = {&out.nrm, &out.dpdu, &out.dpdv, &out.dndu, &out.dndv};
    for (int f = 0; f < 5; ++f) {
        spread(keep[f]->x.data(), kept[f]->x.data());
        spread(keep[f]->y.data(), kept[f]->y.data());
        spread(keep[f]->z.data(), kept[f]->z.data());
    }
    spread(in.pixel.data(), out.pixel.data());
    spread(in.hit.data(), out.hit.data());
    // Then moved by (dx, dy) pixel steps and shrunk: each sub-sample stands
    // for one stratum, so its footprint is 1/strata. Field by field again
    // (one loop over all seventeen arrays did not vectorise: too many
    // pointers to prove apart); the positions first, (u, v) last, since
    // out.u/out.v hold the offsets until then.
    const double* ox = ou;
    const double* oy = ov;
    auto move = [&](const double* base, const float* ddx, const float* ddy, double* __restrict dst) {
        for (size_t i = 0, o = 0; i < in.n; ++i) {
            const size_t k = size_t(strataOf(i)) * strataOf(i);
            const double b = base[i], a = ddx[i], c = ddy[i];
            for (const size_t end = o + k; o < end; ++o) dst[o] = b + ox[o] * a + oy[o] * c;
        }
    };
    move(in.p.x.data(), in.dpdx.x.data(), in.dpdy.x.data(), out.p.x.data());
    move(in.p.y.data(), in.dpdx.y.data(), in.dpdy.y.data(), out.p.y.data());
    move(in.p.z.data(), in.dpdx.z.data(), in.dpdy.z.data(), out.p.z.data());
    for (size_t i = 0, o = 0; i < in.n; ++i) {
        const size_t k = size_t(strataOf(i)) * strataOf(i);
        const double u = in.u[i], ux = in.dudx[i], uy = in.dudy[i], v = in.v[i], vx = in.dvdx[i], vy = in.dvdy[i];
        for (const size_t end = o + k; o < end; ++o) {
            const double dx = ou[o], dy = ov[o];
            ou[o] = u + dx * ux + dy * uy;
            ov[o] = v + dx * vx + dy * vy;
        }
    }
    auto shrink = [&](const float* src, float* dst) {
        for (size_t i = 0, o = 0; i < in.n; ++i) {
            const size_t k = size_t(strataOf(i)) * strataOf(i);
            const float v = src[i] * (1.0f / float(strataOf(i)));
            for (const size_t end = o + k; o < end; ++o) dst[o] = v;
        }
    };
    const Vec3Array<float>* diff[] = {&in.dpdx, &in.dpdy};
    Vec3Array<float>* shrunk[] = {&out.dpdx, &out.dpdy};
    for (int f = 0; f < 2; ++f) {
        shrink(diff[f]->x.data(), shrunk[f]->x.data());
        shrink(diff[f]->y.data(), shrunk[f]->y.data());
        shrink(diff[f]->z.data(), shrunk[f]->z.data());
    }
    shrink(in.dudx.data(), out.dudx.data());
    shrink(in.dudy.data(), out.dudy.data());
    shrink(in.dvdx.data(), out.dvdx.data());
    shrink(in.dvdy.data(), out.dvdy.data());
}

void uniform(const SampleBatch& in, int strata, const uint32_t* key, SampleBatch& out, float* weight) {
    subsample(in, [strata](size_t) { return strata; }, key, out, weight);
}

void perSample(const SampleBatch& in, const uint8_t* strata, const uint32_t* key, SampleBatch& out) {
    subsample(in, [strata](size_t i) { return int(strata[i]); }, key, out, nullptr);
}

}  // namespace

extern const SubsampleKernels kSubsampleKernels = {TEXBAKE_KERNEL_ISA, uniform, perSample};

}  // namespace TEXBAKE_KERNEL_NS
}  // namespace texbake
