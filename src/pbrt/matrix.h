#pragma once
// pbrt's Rotate as a texbake Transform. The scene's other transforms
// (Translate, Scale, LookAt, Transform, ConcatTransform, their products and
// inverses) are Transform's own (texbake/vecmath.h); Rotate keeps pbrt's
// formula, whose diagonal a² + (1 − a²)·cos θ rounds otherwise than
// Transform::rotate's a²·(1 − cos θ) + cos θ, so that an imported matrix has
// the bits pbrt computes.

#include "texbake/vecmath.h"

namespace texbake::pbrt {

/// Right-handed rotation by `degrees` about the axis (x, y, z), each
/// component divided by its length (Rodrigues, as pbrt writes it).
Transform rotate(double degrees, double x, double y, double z);

}  // namespace texbake::pbrt
