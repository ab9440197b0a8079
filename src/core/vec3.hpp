#pragma once
// The vector type of the whole code: three doubles, Eigen's fixed-size vector.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace sinterdem {
using Vec3 = Eigen::Vector3d;
}  // namespace sinterdem
