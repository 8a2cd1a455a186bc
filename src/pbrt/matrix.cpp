#include "pbrt/matrix.h"

#include <cmath>

namespace texbake::pbrt {

Transform rotate(double degrees, double x, double y, double z) {
    const double len = std::sqrt(x * x + y * y + z * z);
    x /= len;
    y /= len;
    z /= len;
    const double th = degrees * M_PI / 180, s = std::sin(th), c = std::cos(th), k = 1 - c;
    Transform t;
    t.m = {x * x + (1 - x * x) * c, x * y * k - z * s,       x * z * k + y * s,       0,
           x * y * k + z * s,       y * y + (1 - y * y) * c, y * z * k - x * s,       0,
           x * z * k - y * s,       y * z * k + x * s,       z * z + (1 - z * z) * c, 0,
           0,                       0,                       0,                       1};
    return t;
}

}  // namespace texbake::pbrt
