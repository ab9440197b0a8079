#pragma once
// The vector type of the whole code: three doubles, Eigen's fixed-size vector.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sinterdem {
using Vec3 = Eigen::Vector3d;

// Whether x lies in the axis-aligned box [lo, hi], faces included.
inline bool inside_box(const Vec3& x, const Vec3& lo, const Vec3& hi) {
    return ((x - lo).array() >= 0).all() && ((hi - x).array() >= 0).all();
}
}  // namespace sinterdem
