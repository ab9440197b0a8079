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

    void apply(ContactBatch& b, const EffectContext& ctx) const override {
        // Locals and restrict pointers: the compiler may then assume that no
        // store in the loop changes a parameter or another lane, and vectorises it.
        const double dt = ctx.step.dt, kt = k_, eta = eta_, mu = mu_;
        const double w_adh = adhesion_weight(ctx.limit_force);
        const std::size_t o = static_cast<std::size_t>(ctx.history_offset);
        double* __restrict hx = b.history[o].data();
        double* __restrict hy = b.history[o + 1].data();
        double* __restrict hz = b.history[o + 2].data();
        const double* __restrict nx = b.normal.x.data();
        const double* __restrict ny = b.normal.y.data();
        const double* __restrict nz = b.normal.z.data();
        const double* __restrict vx = b.v_tangential.x.data();
        const double* __restrict vy = b.v_tangential.y.data();
        const double* __restrict vz = b.v_tangential.z.data();
        const double* __restrict fn_rep = b.fn_repulsive.data();
        const double* __restrict fn_adh = b.fn_adhesion.data();
        const double* __restrict arm_i = b.arm_i.data();
        const double* __restrict arm_j = b.arm_j.data();
        double* __restrict fx_out = b.force.x.data();
        double* __restrict fy_out = b.force.y.data();
        double* __restrict fz_out = b.force.z.data();
        double* __restrict ti_x = b.torque_i.x.data();
        double* __restrict ti_y = b.torque_i.y.data();
        double* __restrict ti_z = b.torque_i.z.data();
        double* __restrict tj_x = b.torque_j.x.data();
        double* __restrict tj_y = b.torque_j.y.data();
        double* __restrict tj_z = b.torque_j.z.data();
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            double xx = hx[k], xy = hy[k], xz = hz[k];
            rotate_into_tangent_plane(xx, xy, xz, nx[k], ny[k], nz[k]);
            xx += vx[k] * dt;
            xy += vy[k] * dt;
            xz += vz[k] * dt;
            double fx = -kt * xx - eta * vx[k], fy = -kt * xy - eta * vy[k],
                   fz = -kt * xz - eta * vz[k];
            const double cap = mu * limit_normal_force(fn_rep[k], fn_adh[k], w_adh);
            const double f2 = fx * fx + fy * fy + fz * fz;
            // Sliding: the force is scaled to the cap and the spring reset to hold it.
            const bool slides = f2 > cap * cap;
            const double f2_safe = f2 > 0 ? f2 : 1.0;
            const double to_cap = cap / std::sqrt(f2_safe);
            const double scale = slides ? to_cap : 1.0;
            fx *= scale;
            fy *= scale;
            fz *= scale;
            const double hold_x = -fx / kt, hold_y = -fy / kt, hold_z = -fz / kt;
            hx[k] = slides ? hold_x : xx;
            hy[k] = slides ? hold_y : xy;
            hz[k] = slides ? hold_z : xz;
            fx_out[k] += fx;
            fy_out[k] += fy;
            fz_out[k] += fz;
            const double cx = ny[k] * fz - nz[k] * fy, cy = nz[k] * fx - nx[k] * fz,
                         cz = nx[k] * fy - ny[k] * fx;
            ti_x[k] -= arm_i[k] * cx;
            ti_y[k] -= arm_i[k] * cy;
            ti_z[k] -= arm_i[k] * cz;
            tj_x[k] -= arm_j[k] * cx;
            tj_y[k] -= arm_j[k] * cy;
            tj_z[k] -= arm_j[k] * cz;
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
