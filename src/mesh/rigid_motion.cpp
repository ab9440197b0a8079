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
    // A conveyor's surface runs, like the rest of the motion, only while moving
    // (a pallet that starts on an event stands still until then).
    if (!moving(t)) return Vec3::Zero();
    return spec_.conveyor + spec_.velocity + spec_.angular_velocity.cross(p - centre_);
}

}  // namespace sinterdem
