// rolling_friction: a constant torque against the relative rolling.
//
//   R_r = -mu_r b |f_n| w/|w|                                  seed, Eq. (5)
//
// w is the relative angular velocity omega_i - omega_j less its twist about the
// normal; |f_n| is the law's limit force (see LimitForce). The lever b is
//   contact_radius:  b = sqrt(R* d), the radius of the contact surface (default:
//                    with the seed's mu_r = 4.0 only this gives sensible torques);
//   particle_radius: b = R*, the effective radius (R on a wall).
// The torque is limited so that it never reverses w within one step:
// |R_r| <= |w| / (dt (1/I_i + 1/I_j)); a contact at rest feels no torque, so a
// resting sphere neither creeps nor oscillates. The torque on j is -R_r.
// Parameters: coefficient mu_r (-), lever. History: none.
#include <cmath>

#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class RollingFriction : public Effect {
public:
    explicit RollingFriction(const ParamValues& p)
        : mu_r_(p.number("coefficient")), contact_lever_(p.word("lever") == "contact_radius") {}

    void apply(ContactBatch& batch, const EffectContext& ctx) const override {
        const double dt = ctx.step.dt;
        for (int k = 0; k < batch.size; ++k) {
            Contact& c = batch.contact[static_cast<std::size_t>(k)];
            const Vec3 w = c.omega_relative - c.omega_relative.dot(c.normal) * c.normal;
            const double wn = w.norm();
            if (wn == 0) continue;
            const double b = contact_lever_ ? std::sqrt(c.r_eff * c.overlap) : c.r_eff;
            double m = mu_r_ * b * limit_normal_force(c, ctx.limit_force);
            const double m_stop = wn / (dt * c.inv_inertia_sum);
            if (m > m_stop) m = m_stop;
            const Vec3 torque = -(m / wn) * w;
            c.torque_i += torque;
            c.torque_j -= torque;
        }
    }

private:
    double mu_r_;
    bool contact_lever_;
};

}  // namespace

EffectInfo rolling_friction_info() {
    return {"rolling_friction",
            EffectStage::rolling,
            "R_r = -mu_r b |f_n| w/|w|, limited so that w never reverses in a step",
            "seed paper Eq. (5)",
            {ParamSpec::number("coefficient", dim::none, {}, "rolling friction mu_r").at_least(0),
             ParamSpec::choice("lever", {"contact_radius", "particle_radius"},
                               "b: contact radius sqrt(R* d), or effective radius R*")},
            [](const ParamValues& p) { return std::make_unique<RollingFriction>(p); }};
}

}  // namespace sinterdem
