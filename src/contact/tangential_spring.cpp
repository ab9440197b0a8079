// tangential_spring: incremental tangential spring-dashpot with a Coulomb cap.
//
//   xi <- rotate(xi) + v_t dt,   F_t = -K_t xi - eta_t v_t,   |F_t| <= mu N   seed, Eq. (2)
//
// v_t is the tangential velocity of i relative to j at the contact point, which
// includes the rotational part (r x omega) of both spheres. xi, the tangential
// displacement, is kept as history (3 doubles) and rotated into the current
// tangent plane each step with its length kept. When |F_t| exceeds mu N the
// contact slides: F_t is scaled to the cap and the spring is reset to hold it,
// xi = -F_t / K_t. N is the law's limit force (see LimitForce).
// Parameters: stiffness K_t (N/m), damping eta_t (N s/m), friction mu (-).
#include <cmath>
#include <sstream>

#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class TangentialSpring : public Effect {
  public:
    explicit TangentialSpring(const ParamValues& p)
        : k_(p.number("stiffness")), eta_(p.number("damping")), mu_(p.number("friction")) {}

    int history_size() const override { return 3; }

    void apply(ContactBatch& batch, const EffectContext& ctx) const override {
        const double dt = ctx.step.dt;
        for (int k = 0; k < batch.size; ++k) {
            Contact& c = batch.contact[static_cast<std::size_t>(k)];
            double* h = c.history + ctx.history_offset;
            Vec3 xi(h[0], h[1], h[2]);
            rotate_into_tangent_plane(xi, c.normal);
            xi += c.v_tangential * dt;
            Vec3 ft = -k_ * xi - eta_ * c.v_tangential;
            const double cap = mu_ * limit_normal_force(c, ctx.limit_force);
            const double f2 = ft.squaredNorm();
            if (f2 > cap * cap) {
                const double f = std::sqrt(f2);
                ft *= f > 0 ? cap / f : 0.0;
                xi = -ft / k_;
            }
            h[0] = xi.x();
            h[1] = xi.y();
            h[2] = xi.z();
            c.force += ft;
            const Vec3 n_x_ft = c.normal.cross(ft);
            c.torque_i -= c.arm_i * n_x_ft;
            c.torque_j -= c.arm_j * n_x_ft;
        }
    }

    std::optional<ContactTime> contact_time(double m_eff, double) const override {
        // A sphere's tangential oscillation at the contact point has effective mass 2/7 m*.
        std::ostringstream cause;
        cause << "tangential_spring.stiffness = " << k_ << " N/m";
        return ContactTime{3.141592653589793 * std::sqrt(2.0 / 7.0 * m_eff / k_), cause.str()};
    }

  private:
    double k_, eta_, mu_;
};

}  // namespace

EffectInfo tangential_spring_info() {
    return {
        "tangential_spring",
        EffectStage::tangential,
        "F_t = -K_t xi - eta_t v_t, |F_t| <= mu N, xi incremental and rotated",
        "seed paper Eq. (2)",
        {ParamSpec::number("stiffness", dim::stiffness, {}, "tangential spring K_t")
             .at_least(0, true),
         ParamSpec::number("damping", dim::damping, 0.0, "tangential dashpot eta_t").at_least(0),
         ParamSpec::number("friction", dim::none, {}, "Coulomb friction coefficient mu")
             .at_least(0)},
        [](const ParamValues& p) { return std::make_unique<TangentialSpring>(p); }};
}

}  // namespace sinterdem
