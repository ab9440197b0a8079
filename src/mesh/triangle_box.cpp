#include "mesh/triangle_box.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace sinterdem {

bool triangle_overlaps_box(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& lo,
                           const Vec3& hi) {
    const Vec3 centre = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    const std::array<Vec3, 3> v = {a - centre, b - centre, c - centre};
    const std::array<Vec3, 3> e = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    // True when the projections of triangle and box on `axis` are apart.
    auto separated = [&](const Vec3& axis) {
        if (axis.squaredNorm() < 1e-30) return false;
        const double p0 = v[0].dot(axis), p1 = v[1].dot(axis), p2 = v[2].dot(axis);
        const double r = half.x() * std::abs(axis.x()) + half.y() * std::abs(axis.y()) +
                         half.z() * std::abs(axis.z());
        return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
    };
    for (int k = 0; k < 3; ++k)
        if (separated(Vec3::Unit(k))) return false;
    if (separated(e[0].cross(e[1]))) return false;
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
            if (separated(Vec3::Unit(k).cross(e[static_cast<std::size_t>(j)]))) return false;
    return true;
}

}  // namespace sinterdem
