#include "core/plane_wall.hpp"

#include <cmath>

#include "core/error.hpp"

namespace sinterdem {

PlaneWall::PlaneWall(std::string name, const Vec3& point, const Vec3& normal,
                     const Vec3& surface_velocity)
    : name_(std::move(name)), point_(point), surface_velocity_(surface_velocity) {
    require(point.allFinite() && normal.allFinite() && normal.norm() > 0,
            "wall " + name_ + ": the plane needs a finite point and a non-zero normal");
    normal_ = normal.normalized();
    // A conveyor moves along its surface only.
    surface_velocity_ -= surface_velocity_.dot(normal_) * normal_;
}

void PlaneWall::candidates(const Vec3& x, double r, double skin,
                           std::vector<std::uint32_t>& out) const {
    const double d = distance(x), range = r + skin;
    if (d < range && d > -range) out.push_back(0);
}

void PlaneWall::touches(const Vec3& x, double r, std::span<const std::uint32_t> candidates,
                        std::vector<WallTouch>& out) const {
    if (candidates.empty()) return;
    const double d = distance(x);
    // A centre behind the plane is outside it: the sphere has passed through.
    if (d < r && d > 0) out.push_back({0, normal_, r - d, x - d * normal_});
}

}  // namespace sinterdem
