#pragma once
// Whether a triangle and an axis-aligned box overlap (separating axis test:
// the box's three axes, the triangle's normal, and the nine edge cross products).
#include "core/vec3.hpp"

namespace sinterdem {

bool triangle_overlaps_box(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& lo,
                           const Vec3& hi);

}  // namespace sinterdem
