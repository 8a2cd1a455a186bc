// Transform's arithmetic (include/texbake/vecmath.h) against closed forms.

#include <doctest/doctest.h>

#include <limits>

#include "texbake/vecmath.h"

using namespace texbake;

TEST_CASE("Transform::inverse: the closed-form inverse of a rotation, scale and translation; singular ones refused") {
    // M = T(t)·R·S: its inverse is S⁻¹·Rᵀ·T(−t) (closed form, not elimination).
    const Vec3 t{1.5, -2, 0.25}, sc{2, 0.5, 4};
    const Transform r = Transform::rotate(37, {1, 2, -0.5});
    const Transform m = Transform::translate(t) * r * Transform::scale(sc);
    Transform rt;  // the rotation's transpose
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rt.at(i, j) = r.at(j, i);
    const Transform expected = Transform::scale({1 / sc.x, 1 / sc.y, 1 / sc.z}) * rt * Transform::translate({-t.x, -t.y, -t.z});
    Transform inv;
    REQUIRE(m.inverse(inv));
    for (int k = 0; k < 16; ++k) CHECK(inv.m[size_t(k)] == doctest::Approx(expected.m[size_t(k)]).epsilon(1e-12));
    CHECK(!Transform::scale({1, 0, 1}).inverse(inv));  // a Scale by 0
    Transform nan;
    nan.m[5] = std::numeric_limits<double>::quiet_NaN();
    CHECK(!nan.inverse(inv));
    // A permutation needs the pivot search (a zero on the diagonal): exact.
    Transform swap;
    swap.m = {0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    REQUIRE(swap.inverse(inv));
    CHECK(inv.m == swap.m);
}
