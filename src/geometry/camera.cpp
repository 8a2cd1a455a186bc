// The camera's frame, and the choice of the camera loops' instruction set.

#include "geometry/camera.h"

#include <algorithm>
#include <cmath>


namespace texbake {

CameraFrame::CameraFrame(const Camera& c, double width, double height) : W(width), H(height) {
    constexpr double kPi = 3.14159265358979323846;
    const Vec3 forward = normalize(c.lookAt - c.eye), right = normalize(cross(forward, c.up)),
               upc = cross(right, forward);
    ex = c.eye.x, ey = c.eye.y, ez = c.eye.z;
    fx = forward.x, fy = forward.y, fz = forward.z;
    rx = right.x, ry = right.y, rz = right.z;
    ux = upc.x, uy = upc.y, uz = upc.z;
    const double tanHalf = std::tan(c.fovDegrees * kPi / 360.0);
    kx = tanHalf * std::max(W / H, 1.0);
    ky = tanHalf * std::max(H / W, 1.0);
}

}  // namespace texbake
