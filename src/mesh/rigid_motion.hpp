#pragma once
// The prescribed rigid motion of a mesh: translation at a velocity, rotation at
// an angular velocity about a centre that moves with it, and a conveyor surface
// velocity on a mesh that stays still. It starts at a time, or when started by
// an event (start()), e.g. the pallet when the bed reaches 630 mm.
#include "core/vec3.hpp"

namespace sinterdem {

struct RigidMotionSpec {
    Vec3 velocity = Vec3::Zero();          // m/s
    Vec3 angular_velocity = Vec3::Zero();  // rad/s
    Vec3 centre = Vec3::Zero();            // m, centre of rotation at the start
    Vec3 conveyor = Vec3::Zero();          // m/s, surface velocity (should lie in the surface)
    double start_time = 0;                 // s
    double stop_time = 1e300;              // s: the motion ends (a gate that has slid away stays)
    bool on_event = false;                 // wait for start() as well as start_time
};

// The pose maps the mesh's own frame (as loaded) to the world: p = R p_body + t.
struct Pose {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
    Vec3 translation = Vec3::Zero();
    Vec3 to_body(const Vec3& p) const { return rotation.transpose() * (p - translation); }
    Vec3 to_world(const Vec3& p) const { return rotation * p + translation; }
};

class RigidMotion {
  public:
    explicit RigidMotion(const RigidMotionSpec& spec = {}) : spec_(spec), centre_(spec.centre) {}
    bool moving(double t) const {
        return t >= spec_.start_time && t < spec_.stop_time && (!spec_.on_event || started_);
    }
    void start() { started_ = true; }
    bool started() const { return started_; }
    // Advances the pose over a step of dt that ends at time t.
    void advance(Pose& pose, double t, double dt);
    // Velocity of the mesh's surface at a world point, conveyor included.
    Vec3 velocity_at(const Vec3& p, double t) const;
    // Whether that velocity is zero at every point at time t.
    bool still(double t) const {
        return !moving(t) || (spec_.angular_velocity == Vec3::Zero() &&
                              spec_.conveyor + spec_.velocity == Vec3::Zero());
    }
    const RigidMotionSpec& spec() const { return spec_; }

    // What a checkpoint keeps.
    struct State {
        Vec3 centre;
        bool started;
        double now;
    };
    State state() const { return {centre_, started_, now_}; }
    void set_state(const State& s) {
        centre_ = s.centre;
        started_ = s.started;
        now_ = s.now;
    }

  private:
    RigidMotionSpec spec_;
    Vec3 centre_;
    bool started_ = false;
    double now_ = 0;
};

}  // namespace sinterdem
