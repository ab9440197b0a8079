#pragma once
// The vector type of the whole code: three doubles, Eigen's fixed-size vector.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sinterdem {
using Vec3 = Eigen::Vector3d;

// Whether x lies in the axis-aligned box [lo, hi], faces included (a NaN, or an
// infinite x on an infinite face, is outside). Without a branch (`&`, not
// `&&`): its callers test every particle, and which are inside follows no
// order a predictor learns (the bed gauge's pass cost as much as a step's kick
// and drift with branches).
inline bool inside_box(const Vec3& x, const Vec3& lo, const Vec3& hi) {
    return (x.x() - lo.x() >= 0) & (x.y() - lo.y() >= 0) & (x.z() - lo.z() >= 0) &
           (hi.x() - x.x() >= 0) & (hi.y() - x.y() >= 0) & (hi.z() - x.z() >= 0);
}

// The squared distance from x to the axis-aligned box [lo, hi] (zero inside;
// a face at infinity is never nearer than zero).
inline double box_distance2(const Vec3& x, const Vec3& lo, const Vec3& hi) {
    return (lo - x).cwiseMax(x - hi).cwiseMax(0.0).squaredNorm();
}
}  // namespace sinterdem
