// rolling_friction: a torque against the relative rolling, at most Eq. (5).
//
//   R_r = -mu_r b |f_n| w/|w|   while rolling                 seed, Eq. (5)
//
// w is the relative angular velocity omega_i - omega_j less its twist about the
// normal; |f_n| is the law's limit force (see LimitForce). The lever b is
//   contact_radius:  b = sqrt(R* d), the radius of the contact surface (default:
//                    with the seed's mu_r = 4.0 only this gives sensible torques);
//   particle_radius: b = R*, the effective radius (R on a wall).
//
// Eq. (5) is a Coulomb law for rolling: a constant torque while the contact rolls,
// and any torque up to it while the contact is at rest. A constant torque alone,
// switched off at w = 0, lets a resting sphere under a steady torque (on an
// incline, in a heap) creep at w = T dt / I, since the torque is always one step
// late. So the static branch is an elastic-plastic rolling spring, like the
// tangential one: phi, the relative rolling angle, is kept as history (3 doubles)
// and rotated into the tangent plane; M = -k_r phi - eta_r w, and when
// |M| > mu_r b |f_n| the contact rolls: M is Eq. (5) exactly, the spring is reset
// to hold it, and the torque is limited so that it never reverses w within one
// step, |M| <= |w| / (dt (1/I_i + 1/I_j)).
// k_r = stiffness_ratio K_n R*^2 (K_n from the normal effect) and
// eta_r = 2 damping_ratio sqrt(I* k_r), I* = 1/(1/I_i + 1/I_j).
// Parameters: coefficient mu_r (-), lever, stiffness_ratio (-), damping_ratio (-).
#include <cmath>
#include <numbers>
#include <sstream>

#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class RollingFriction : public Effect {
  public:
    explicit RollingFriction(const ParamValues& p)
        : mu_r_(p.number("coefficient")),
          contact_lever_(p.word("lever") == "contact_radius"),
          stiffness_ratio_(p.number("stiffness_ratio")),
          damping_ratio_(p.number("damping_ratio")) {}

    int history_size() const override { return 3; }

    void apply(ContactBatch& batch, const EffectContext& ctx) const override {
        const double dt = ctx.step.dt;
        for (int k = 0; k < batch.size; ++k) {
            Contact& c = batch.contact[static_cast<std::size_t>(k)];
            double* h = c.history + ctx.history_offset;
            const Vec3 w = c.omega_relative - c.omega_relative.dot(c.normal) * c.normal;
            Vec3 phi(h[0], h[1], h[2]);
            rotate_into_tangent_plane(phi, c.normal);
            phi += w * dt;
            const double kr = stiffness_ratio_ * c.kn * c.r_eff * c.r_eff;
            const double eta = 2 * damping_ratio_ * std::sqrt(kr / c.inv_inertia_sum);
            Vec3 m = -kr * phi - eta * w;
            const double b = contact_lever_ ? std::sqrt(c.r_eff * c.overlap) : c.r_eff;
            const double m_max = mu_r_ * b * limit_normal_force(c, ctx.limit_force);
            const double mn2 = m.squaredNorm();
            if (mn2 > m_max * m_max) {
                const double mn = std::sqrt(mn2);
                const double wn = w.norm();
                const double m_stop = wn / (dt * c.inv_inertia_sum);
                if (wn > 0 && m_stop < m_max) {
                    // The contact stops rolling within this step: it stops with
                    // no torque stored in the spring, which would reverse w.
                    m = -(m_stop / wn) * w;
                    phi.setZero();
                } else {
                    m = wn > 0 ? Vec3(-(m_max / wn) * w) : Vec3(m * (m_max / mn));
                    phi = kr > 0 ? Vec3(-m / kr) : Vec3::Zero();
                }
            }
            h[0] = phi.x();
            h[1] = phi.y();
            h[2] = phi.z();
            c.torque_i += m;
            c.torque_j -= m;
        }
    }

    std::optional<ContactTime> contact_time(double m_eff, double kn) const override {
        // Rolling oscillation of a sphere on a wall: I = 2/5 m R^2 against k_r.
        if (stiffness_ratio_ <= 0 || kn <= 0) return {};
        std::ostringstream cause;
        cause << "rolling_friction.stiffness_ratio = " << stiffness_ratio_;
        return ContactTime{std::numbers::pi * std::sqrt(0.4 * m_eff / (stiffness_ratio_ * kn)),
                           cause.str()};
    }

  private:
    double mu_r_;
    bool contact_lever_;
    double stiffness_ratio_, damping_ratio_;
};

}  // namespace

EffectInfo rolling_friction_info() {
    return {"rolling_friction",
            EffectStage::rolling,
            "R_r = -mu_r b |f_n| w/|w| while rolling; an elastic-plastic rolling spring at rest",
            "seed paper Eq. (5)",
            {ParamSpec::number("coefficient", dim::none, {}, "rolling friction mu_r").at_least(0),
             ParamSpec::choice("lever", {"contact_radius", "particle_radius"},
                               "b: contact radius sqrt(R* d), or effective radius R*"),
             ParamSpec::number("stiffness_ratio", dim::none, 0.25,
                               "rolling spring k_r = ratio K_n R*^2 (static branch)")
                 .at_least(0, true),
             ParamSpec::number("damping_ratio", dim::none, 0.3,
                               "rolling dashpot as a fraction of critical (static branch)")
                 .at_least(0)},
            [](const ParamValues& p) { return std::make_unique<RollingFriction>(p); }};
}

}  // namespace sinterdem
