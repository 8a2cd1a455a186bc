#pragma once
// The perspective camera's hot loop — ray generation, the hit on the plane,
// sphere or cylinder, the hit's derivatives on the tangent plane and the
// least squares for du/dv — compiled once per instruction set (a per-ISA
// family: core/isa_family.h). Every variant performs the same IEEE operations in the same
// order (no FMA contraction; sqrt, division and the float conversions are
// correctly rounded), so all give the bits of the per-sample formulation
// (tests/reference/camera_scalar.h; tests/geometry/test_camera.cpp compares every
// instruction set with it).

#include <cstddef>
#include <cstdint>

#include "core/isa_family.h"
#include "texbake/scene.h"
#include "core/sample_batch.h"

namespace texbake {

/// The perspective camera as the loops use it: the ray through raster point
/// (x, y) has direction forward + right·sx + up·sy with sx = (2x/W − 1)·kx
/// and sy = (1 − 2y/H)·ky.
struct CameraFrame {
    double ex, ey, ez;                          // the eye
    double fx, fy, fz, rx, ry, rz, ux, uy, uz;  // forward, right, up
    double kx, ky, W, H;
    /// The camera's frame and the image-plane scale for a W × H raster.
    CameraFrame(const Camera& c, double width, double height);
};

struct CameraKernels {
    const char* isa;
    /// Fills samples [0, n) of b (already sized) for raster positions
    /// (rx[i], ry[i]) seen through camera c on surface s, differentials for a
    /// step of `footprint` pixels (the derivative at the point times the step).
    /// coverage (may be null) and the count returned: Scene::generate's.
    size_t (*run)(const CameraFrame& c, const Surface& s, const double* rx, const double* ry, const uint32_t* pixel,
                size_t n, double footprint, SampleBatch& b, float* coverage);
    /// The same without a camera on the plane z = 0: the bake grid, raster
    /// (rx, ry) of a W × H image at (u, v) = (rx/W, 1 − ry/H). Fills pixel,
    /// hit and the `fields` (SampleField bits) only.
    void (*grid)(const double* rx, const double* ry, const uint32_t* pixel, size_t n, double footprint, double W,
                 double H, SampleBatch& b, unsigned fields);
};

/// The kernels of the best build the chosen level runs (core/isa.h).
const CameraKernels& cameraKernels();
/// Kernels of one instruction set; null when this build or CPU lacks it.
const CameraKernels* cameraKernelsFor(const char* isa);

TEXBAKE_PER_ISA_TABLES(CameraKernels, kCameraKernels)

}  // namespace texbake
