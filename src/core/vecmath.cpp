#include "texbake/vecmath.h"

#include <cmath>
#include <utility>

namespace texbake {

Transform Transform::translate(const Vec3& d) {
    Transform t;
    t.m[3] = d.x;
    t.m[7] = d.y;
    t.m[11] = d.z;
    return t;
}

Transform Transform::scale(const Vec3& s) {
    Transform t;
    t.m[0] = s.x;
    t.m[5] = s.y;
    t.m[10] = s.z;
    return t;
}

Transform Transform::rotate(double degrees, const Vec3& axis) {
    // Rodrigues' rotation formula for a unit axis a: R = cI + s[a]x + (1-c)aa^T.
    Vec3 a = normalize(axis);
    double th = degrees * 3.14159265358979323846 / 180.0;
    double c = std::cos(th), s = std::sin(th), k = 1 - c;
    Transform t;
    t.m = {a.x * a.x * k + c,       a.x * a.y * k - a.z * s, a.x * a.z * k + a.y * s, 0,
           a.x * a.y * k + a.z * s, a.y * a.y * k + c,       a.y * a.z * k - a.x * s, 0,
           a.x * a.z * k - a.y * s, a.y * a.z * k + a.x * s, a.z * a.z * k + c,       0,
           0,                       0,                       0,                       1};
    return t;
}

Transform Transform::operator*(const Transform& o) const {
    Transform r;
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            double sum = 0;
            for (int k = 0; k < 4; ++k) sum += m[i * 4 + k] * o.m[k * 4 + j];
            r.m[i * 4 + j] = sum;
        }
    return r;
}

bool Transform::isIdentity() const { return m == Transform{}.m; }

bool Transform::inverse(Transform& inv) const {
    Transform a = *this;
    inv = Transform{};
    for (int c = 0; c < 4; ++c) {
        int piv = c;
        for (int r = c + 1; r < 4; ++r)
            if (std::fabs(a.at(r, c)) > std::fabs(a.at(piv, c))) piv = r;
        if (!(std::fabs(a.at(piv, c)) > 1e-300)) return false;
        for (int j = 0; j < 4; ++j) {
            std::swap(a.at(c, j), a.at(piv, j));
            std::swap(inv.at(c, j), inv.at(piv, j));
        }
        const double d = a.at(c, c);
        for (int j = 0; j < 4; ++j) {
            a.at(c, j) /= d;
            inv.at(c, j) /= d;
        }
        for (int r = 0; r < 4; ++r) {
            if (r == c) continue;
            const double f = a.at(r, c);
            for (int j = 0; j < 4; ++j) {
                a.at(r, j) -= f * a.at(c, j);
                inv.at(r, j) -= f * inv.at(c, j);
            }
        }
    }
    for (double x : inv.m)
        if (!std::isfinite(x)) return false;
    return true;
}

}  // namespace texbake
