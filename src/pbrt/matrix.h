#pragma once
// pbrt's transforms as 4×4 matrices in double (row-major, points as
// columns): what the scene's Translate, Scale, Rotate, LookAt, Transform
// and ConcatTransform directives build.

#include <array>

namespace texbake::pbrt {

using Mat4 = std::array<std::array<double, 4>, 4>;

Mat4 identity();
Mat4 mul(const Mat4& a, const Mat4& b);
bool isIdentity(const Mat4& m);
/// Gauss-Jordan with partial pivoting; false if singular.
bool invert(const Mat4& a, Mat4& inv);
Mat4 translate(double x, double y, double z);
Mat4 scale(double x, double y, double z);
/// Right-handed rotation by `degrees` about the unit axis (Rodrigues).
Mat4 rotate(double degrees, double x, double y, double z);

}  // namespace texbake::pbrt
