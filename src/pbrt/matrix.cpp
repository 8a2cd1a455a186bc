#include "pbrt/matrix.h"

#include <cmath>

namespace texbake::pbrt {

Mat4 identity() {
    Mat4 m{};
    for (int i = 0; i < 4; ++i) m[i][i] = 1;
    return m;
}

Mat4 mul(const Mat4& a, const Mat4& b) {
    Mat4 m{};
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k) m[i][j] += a[i][k] * b[k][j];
    return m;
}

bool isIdentity(const Mat4& m) {
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            if (m[i][j] != (i == j ? 1.0 : 0.0)) return false;
    return true;
}

bool invert(const Mat4& a, Mat4& inv) {
    Mat4 m = a;
    inv = identity();
    for (int c = 0; c < 4; ++c) {
        int piv = c;
        for (int r = c + 1; r < 4; ++r)
            if (std::fabs(m[r][c]) > std::fabs(m[piv][c])) piv = r;
        if (!(std::fabs(m[piv][c]) > 1e-300)) return false;
        std::swap(m[c], m[piv]);
        std::swap(inv[c], inv[piv]);
        const double d = m[c][c];
        for (int j = 0; j < 4; ++j) {
            m[c][j] /= d;
            inv[c][j] /= d;
        }
        for (int r = 0; r < 4; ++r) {
            if (r == c) continue;
            const double f = m[r][c];
            for (int j = 0; j < 4; ++j) {
                m[r][j] -= f * m[c][j];
                inv[r][j] -= f * inv[c][j];
            }
        }
    }
    for (auto& row : inv)
        for (double& x : row)
            if (!std::isfinite(x)) return false;
    return true;
}

Mat4 translate(double x, double y, double z) {
    Mat4 m = identity();
    m[0][3] = x;
    m[1][3] = y;
    m[2][3] = z;
    return m;
}

Mat4 scale(double x, double y, double z) {
    Mat4 m = identity();
    m[0][0] = x;
    m[1][1] = y;
    m[2][2] = z;
    return m;
}

Mat4 rotate(double degrees, double x, double y, double z) {
    const double len = std::sqrt(x * x + y * y + z * z);
    x /= len;
    y /= len;
    z /= len;
    const double th = degrees * M_PI / 180, s = std::sin(th), c = std::cos(th), k = 1 - c;
    Mat4 m = identity();
    m[0] = {x * x + (1 - x * x) * c, x * y * k - z * s, x * z * k + y * s, 0};
    m[1] = {x * y * k + z * s, y * y + (1 - y * y) * c, y * z * k - x * s, 0};
    m[2] = {x * z * k - y * s, y * z * k + x * s, z * z + (1 - z * z) * c, 0};
    return m;
}

}  // namespace texbake::pbrt
