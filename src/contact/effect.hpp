#pragma once
// An effect is one term of the contact law (README.md, "The contact law"). Each lives in
// its own file that opens with its equation and source, and is listed by one
// line in registry.cpp. The law runs its effects over a batch in stage order.
//
// An effect's apply() is a loop over the lanes of the batch. Write it as
// tangential_spring.cpp does, so that it vectorises: the parameters copied to
// locals, `#pragma GCC ivdep` on the loop, no branch (compute both sides, then
// select on one comparison of doubles), no function call but inline math and
// std::sqrt. Check with -fopt-info-vec that GCC reports "loop vectorized".
#include <cmath>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/contact_model.hpp"
#include "core/params.hpp"

namespace sinterdem {

// Which normal force caps the tangential force and scales the rolling torque:
// the normal effect's spring + dashpot force less a share s of the adhesion,
// max(0, F_n - s F_adh).
//  repulsive (s = 0): max(0, F_n).
//  net       (s = 1): max(0, F_n - F_adh), the compressive load alone.
// With a constant adhesion a resting contact carries F_n = W + F_adh, so
// "repulsive" lets adhesion raise the frictional strength (cohesive heaps stand
// steeper) while "net" leaves friction to the external load alone; a share in
// between is the case key limit_force = s (a number, so that a study can
// calibrate it).
struct LimitForce {
    double adhesion_share = 0;  // s, in [0, 1]
    static const LimitForce repulsive, net;
};
inline constexpr LimitForce LimitForce::repulsive{0.0};
inline constexpr LimitForce LimitForce::net{1.0};

// In a batch loop: `adhesion_weight` is adhesion_weight(which), taken out of the
// loop so that the loop has no branch.
inline double adhesion_weight(LimitForce which) {
    return which.adhesion_share;
}
inline double limit_normal_force(double fn_repulsive, double fn_adhesion, double adhesion_weight) {
    const double fn = fn_repulsive - adhesion_weight * fn_adhesion;
    return fn > 0 ? fn : 0.0;
}

// Adds an attractive normal force f to contact k of a batch: along -normal on
// i, and to the adhesion the limit force may take off (see LimitForce). The
// attractive effects (adhesion, surface_adhesion, capillary_bridge) all add
// theirs this way.
inline void add_attraction(ContactBatch& b, int k, double f) {
    b.fn_adhesion[k] += f;
    b.force.x[k] -= f * b.normal.x[k];
    b.force.y[k] -= f * b.normal.y[k];
    b.force.z[k] -= f * b.normal.z[k];
}

// The relative rolling velocity w of contact k: omega_i - omega_j less its
// twist about the normal.
struct RollingVelocity {
    double x, y, z;
};
inline RollingVelocity rolling_velocity(const ContactBatch& b, int k) {
    const double ox = b.omega_relative.x[k], oy = b.omega_relative.y[k], oz = b.omega_relative.z[k];
    const double twist = ox * b.normal.x[k] + oy * b.normal.y[k] + oz * b.normal.z[k];
    return {ox - twist * b.normal.x[k], oy - twist * b.normal.y[k], oz - twist * b.normal.z[k]};
}

// Turns a history vector v (a tangential or rolling displacement) into the current
// tangent plane of normal n, keeping its length. It is left as it is, to
// round-off, when the normal has not turned (a resting bed). Branch-free, so
// that a batch loop that calls it vectorises.
inline void rotate_into_tangent_plane(double& x, double& y, double& z, double nx, double ny,
                                      double nz) {
    const double length2 = x * x + y * y + z * z, along = x * nx + y * ny + z * nz;
    const double rx = x - along * nx, ry = y - along * ny, rz = z - along * nz;
    const double l2 = rx * rx + ry * ry + rz * rz;
    const double l2_safe = l2 > 0 ? l2 : 1.0;
    const double stretch = std::sqrt(length2 / l2_safe);
    const double scale = l2 > 0 ? stretch : 0.0;
    const bool turned = along * along > 1e-24 * length2;
    x = turned ? rx * scale : x;
    y = turned ? ry * scale : y;
    z = turned ? rz * scale : z;
}

// rotate_into_tangent_plane() for the history vector (x, y, z) of every
// contact of the batch, in a loop of its own before the effect's: its
// division and square root, then the effect's own (the friction caps), made
// one chain per contact longer than the out-of-order window covers; apart,
// the contacts' chains overlap. The same operations: the same bits.
inline void rotate_into_tangent_planes(const ContactBatch& b, Lane& x, Lane& y, Lane& z) {
    const int n = b.size;
#pragma GCC ivdep
    for (int k = 0; k < n; ++k)
        rotate_into_tangent_plane(x[k], y[k], z[k], b.normal.x[k], b.normal.y[k], b.normal.z[k]);
}

struct EffectContext {
    StepContext step;
    LimitForce limit_force;
    int history_offset;  // this effect's first history entry in Contact::history
};

// Stage order within the law: an effect of a later stage sees the results of the earlier.
enum class EffectStage { normal = 0, adhesion = 1, tangential = 2, rolling = 3 };

class Effect {
  public:
    virtual ~Effect() = default;
    virtual int history_size() const { return 0; }
    virtual void apply(ContactBatch& batch, const EffectContext& ctx) const = 0;
    // The normal stiffness, for the normal effect (other effects may scale with it).
    virtual std::optional<double> normal_stiffness() const { return {}; }
    // The period this effect's spring imposes on a contact of effective mass
    // m_eff and normal stiffness kn, if it has a spring.
    virtual std::optional<ContactTime> contact_time(double /*m_eff*/, double /*kn*/) const {
        return {};
    }
    // How far beyond touching this effect acts, m (ContactModel::reach). Every
    // effect sees the contacts across a gap (overlap d <= 0) once any effect of
    // the law reaches: one that does not act there must add nothing for them
    // and let its history go.
    virtual double reach() const { return 0; }
};

struct EffectInfo {
    std::string name;  // = file name = case keyword
    EffectStage stage;
    std::string equation;  // one line
    std::string source;    // where the equation comes from
    std::vector<ParamSpec> params;
    std::function<std::unique_ptr<Effect>(const ParamValues&)> make;
};

}  // namespace sinterdem
