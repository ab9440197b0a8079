#include "mesh/rigid_motion.hpp"

namespace sinterdem {

void RigidMotion::advance(Pose& pose, double t, double dt) {
    now_ = t;
    if (!moving(t)) return;
    const double angle = spec_.angular_velocity.norm() * dt;
    if (angle > 0) {
        const Eigen::Matrix3d r =
            Eigen::AngleAxisd(angle, spec_.angular_velocity.normalized()).toRotationMatrix();
        pose.rotation = r * pose.rotation;
        pose.translation = centre_ + r * (pose.translation - centre_);
    }
    pose.translation += spec_.velocity * dt;
    centre_ += spec_.velocity * dt;
}

Vec3 RigidMotion::velocity_at(const Vec3& p, double t) const {
    Vec3 v = spec_.conveyor;
    if (moving(t)) v += spec_.velocity + spec_.angular_velocity.cross(p - centre_);
    return v;
}

}  // namespace sinterdem
