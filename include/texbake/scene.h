#pragma once
// The synthetic world texbake renders: one analytic surface, seen either
// through the bake grid (pixel (i, j) ↦ (u, v)) or through a perspective
// camera with ray differentials.

#include <optional>

#include <cstddef>
#include <cstdint>

#include "texbake/vecmath.h"

namespace texbake {

struct SampleBatch;  // the library's batch of surface samples (internal)

enum class Shape { Plane, Sphere, Cylinder };

/// A point of the surface with its partial derivatives.
struct SurfacePoint {
    Vec3 p, n, dpdu, dpdv;
    Vec3 dndu, dndv;  ///< the normal's partials (Weingarten; 0 on the plane)
};

struct Surface {
    Shape shape = Shape::Plane;
    double radius = 1, zmin = -1, zmax = 1;
    /// "outline": "hard": every pixel on the surface or off it, by its centre
    /// (ID maps, masks); by default a pixel the outline (or the plane's
    /// horizon) crosses is the covered share of the surface's value.
    bool hardOutline = false;

    /// p(u, v), n, dpdu, dpdv in closed form (docs/format.md's table).
    SurfacePoint at(double u, double v) const;
};

struct Camera {
    Vec3 eye{0, 0, 1}, lookAt{0, 0, 0}, up{0, 1, 0};
    double fovDegrees = 45;
};

struct Scene {
    int width = 512, height = 512;
    Surface surface;
    std::optional<Camera> camera;

    /// Fills `batch` with the samples at raster positions (rx[i], ry[i])
    /// (x right, y down, pixel centres at +0.5). Differentials describe a
    /// step of `footprint` pixels (1 for rendering; smaller for sub-samples).
    /// With `coverage`, also each sample's share of its footprint square
    /// (footprint × footprint pixels around it) whose rays meet the surface:
    /// exact across the plane's horizon, where a sample whose centre misses
    /// but whose square does not is moved onto the plane (half-way to the
    /// square's farthest covered corner, in h = −eye.z·dir.z); elsewhere 1
    /// for a hit and 0 for a miss. Returns how many samples the horizon
    /// crosses (0 without `coverage`). `fields`: the batch fields its readers
    /// need (the library's SampleField bits; all by default) — the bake grid
    /// on the plane fills only those, the other paths every field.
    size_t generate(const double* rx, const double* ry, const uint32_t* pixel, size_t n,
                    double footprint, SampleBatch& batch, float* coverage = nullptr, unsigned fields = ~0u) const;

    /// Baking only: the sample at surface point (u, v) with the bake grid's
    /// differentials for this resolution.
    void generateAtUV(double u, double v, SampleBatch& batch) const;
};

}  // namespace texbake
