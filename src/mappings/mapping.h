#pragma once
// Texture-coordinate generation: surface samples in, texture coordinates and
// their screen-space derivatives out, analytically (no finite differences).

#include <string>

#include "core/sample_batch.h"
#include "texbake/vecmath.h"

namespace texbake {

class Mapping {
  public:
    virtual ~Mapping() = default;
    virtual bool is3D() const = 0;
    /// The batch fields map2D / map3D read (SampleField bits).
    virtual unsigned reads() const = 0;
    /// 2D mappings: fills s, t and ds/dx, ds/dy, dt/dx, dt/dy for every sample.
    virtual void map2D(const SampleBatch&, TexCoord2D&) const {}
    /// 3D mappings: fills the texture-space point and its differentials.
    virtual void map3D(const SampleBatch&, TexCoord3D&) const {}
    /// The differentials out are the Jacobian times the differentials in,
    /// whatever their size (uv, planar, solid); the spherical and
    /// cylindrical mappings clamp theirs to one period, so they are not.
    virtual bool differentialsLinear() const { return true; }
    /// A 3D mapping that is p ↦ M·p with differentials M·dp (each component
    /// through finiteOr0) returns M, so a consumer can apply it on the fly
    /// instead of reading map3D's arrays; null for every other mapping.
    virtual const Transform* affine3D() const { return nullptr; }
};

}  // namespace texbake
