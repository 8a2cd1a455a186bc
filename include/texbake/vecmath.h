#pragma once
// Small vector and transform types. Positions are double (textures far from
// the origin must not quantise); differentials are float.

#include <array>
#include <cmath>

namespace texbake {

struct Vec3 {
    double x = 0, y = 0, z = 0;
    Vec3() = default;
    constexpr Vec3(double x_, double y_, double z_) : x(x_), y(y_), z(z_) {}
    Vec3 operator+(const Vec3& o) const { return {x + o.x, y + o.y, z + o.z}; }
    Vec3 operator-(const Vec3& o) const { return {x - o.x, y - o.y, z - o.z}; }
    Vec3 operator*(double s) const { return {x * s, y * s, z * s}; }
    Vec3 operator-() const { return {-x, -y, -z}; }
    double operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
};
inline Vec3 operator*(double s, const Vec3& v) { return v * s; }
inline double dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
    return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
inline double length(const Vec3& v) { return std::sqrt(dot(v, v)); }
inline Vec3 normalize(const Vec3& v) {
    double l = length(v);
    return l > 0 ? v * (1 / l) : Vec3{};
}
inline bool isFinite(const Vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// An affine map of 3D space, stored as a row-major 4x4 matrix whose last row
/// is (0, 0, 0, 1). Applied to column vectors: p' = M p.
struct Transform {
    std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

    static Transform translate(const Vec3& d);
    static Transform scale(const Vec3& s);
    /// Rotation by `degrees` about `axis` (right-handed, axis need not be unit).
    static Transform rotate(double degrees, const Vec3& axis);

    /// this ∘ other: applies `other` first, then this.
    Transform operator*(const Transform& other) const;

    Vec3 applyPoint(const Vec3& p) const {
        return {m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
                m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
                m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]};
    }
    Vec3 applyVector(const Vec3& v) const {
        return {m[0] * v.x + m[1] * v.y + m[2] * v.z,
                m[4] * v.x + m[5] * v.y + m[6] * v.z,
                m[8] * v.x + m[9] * v.y + m[10] * v.z};
    }
    bool isIdentity() const;
    /// The inverse, by Gauss-Jordan elimination with partial pivoting (the
    /// row of the largest |entry| in each column); false, and `inv`
    /// unspecified, for a singular matrix (a pivot under 1e-300) or a
    /// non-finite result.
    bool inverse(Transform& inv) const;
    /// Entry (row, column) of the row-major matrix.
    double& at(int row, int col) { return m[size_t(row * 4 + col)]; }
    double at(int row, int col) const { return m[size_t(row * 4 + col)]; }
};

}  // namespace texbake
