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
// With cap = "spring" (LIGGGHTS's `tangential history`) the cap is on the
// spring's force alone: |K_t xi| <= mu N, and the dashpot is added only while
// the contact sticks (a sliding contact then carries mu N exactly; a sticking
// one may carry more). LIGGGHTS takes N as |F_n| of the normal model; here it
// is the law's limit force, which differs only while the dashpot pulls.
// Parameters: stiffness K_t (N/m), damping eta_t (N s/m), friction mu (-), cap.
#include <cmath>
#include <sstream>

#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class TangentialSpring : public Effect {
  public:
    explicit TangentialSpring(const ParamValues& p)
        : k_(p.number("stiffness")),
          eta_(p.number("damping")),
          mu_(p.number("friction")),
          cap_spring_(p.word("cap") == "spring") {}

    int history_size() const override { return 3; }

    void apply(ContactBatch& b, const EffectContext& ctx) const override {
        if (cap_spring_)
            run<true>(b, ctx);
        else
            run<false>(b, ctx);
    }

    std::optional<ContactTime> contact_time(double m_eff, double) const override {
        // A sphere's tangential oscillation at the contact point has effective mass 2/7 m*.
        std::ostringstream cause;
        cause << "tangential_spring.stiffness = " << k_ << " N/m";
        return ContactTime{3.141592653589793 * std::sqrt(2.0 / 7.0 * m_eff / k_), cause.str()};
    }

  private:
    template <bool spring_cap>
    void run(ContactBatch& b, const EffectContext& ctx) const {
        // The parameters as locals, and `ivdep` (no lane depends on another): the
        // compiler then knows that no store in the loop changes them, and vectorises it.
        const double dt = ctx.step.dt, kt = k_, eta = eta_, mu = mu_;
        const double inv_kt = 1.0 / kt;  // a product in the loop: a division costs ten
        const double w_adh = adhesion_weight(ctx.limit_force);
        auto [hx, hy, hz] = b.history_vector(ctx.history_offset);
        rotate_into_tangent_planes(b, hx, hy, hz);
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            double xx = hx[k], xy = hy[k], xz = hz[k];
            xx += b.v_tangential.x[k] * dt;
            xy += b.v_tangential.y[k] * dt;
            xz += b.v_tangential.z[k] * dt;
            // The dashpot, in the capped force or (spring_cap) added after while sticking.
            const double dx = -eta * b.v_tangential.x[k], dy = -eta * b.v_tangential.y[k],
                         dz = -eta * b.v_tangential.z[k];
            double fx = -kt * xx, fy = -kt * xy, fz = -kt * xz;
            if constexpr (!spring_cap) {
                fx += dx;
                fy += dy;
                fz += dz;
            }
            const double cap = mu * limit_normal_force(b.fn_repulsive[k], b.fn_adhesion[k], w_adh);
            const double f2 = fx * fx + fy * fy + fz * fz;
            // Sliding: the force is scaled to the cap and the spring reset to hold it.
            const bool slides = f2 > cap * cap;
            const double f2_safe = f2 > 0 ? f2 : 1.0;
            const double to_cap = cap / std::sqrt(f2_safe);
            const double scale = slides ? to_cap : 1.0;
            fx *= scale;
            fy *= scale;
            fz *= scale;
            const double hold_x = -fx * inv_kt, hold_y = -fy * inv_kt, hold_z = -fz * inv_kt;
            // Across a gap (d <= 0) the cap is zero, so is the force, and the
            // spring is let go.
            const bool touching = b.overlap[k] > 0;
            hx[k] = touching ? (slides ? hold_x : xx) : 0.0;
            hy[k] = touching ? (slides ? hold_y : xy) : 0.0;
            hz[k] = touching ? (slides ? hold_z : xz) : 0.0;
            if constexpr (spring_cap) {
                fx += slides ? 0.0 : dx;
                fy += slides ? 0.0 : dy;
                fz += slides ? 0.0 : dz;
            }
            b.force.x[k] += fx;
            b.force.y[k] += fy;
            b.force.z[k] += fz;
            const double cx = b.normal.y[k] * fz - b.normal.z[k] * fy,
                         cy = b.normal.z[k] * fx - b.normal.x[k] * fz,
                         cz = b.normal.x[k] * fy - b.normal.y[k] * fx;
            b.torque_i.x[k] -= b.arm_i[k] * cx;
            b.torque_i.y[k] -= b.arm_i[k] * cy;
            b.torque_i.z[k] -= b.arm_i[k] * cz;
            b.torque_j.x[k] -= b.arm_j[k] * cx;
            b.torque_j.y[k] -= b.arm_j[k] * cy;
            b.torque_j.z[k] -= b.arm_j[k] * cz;
        }
    }

    double k_, eta_, mu_;
    bool cap_spring_;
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
             .at_least(0),
         ParamSpec::choice("cap", {"total", "spring"},
                           "what mu N caps: spring and dashpot together, or the spring alone "
                           "with the dashpot added while sticking (LIGGGHTS's history)")},
        [](const ParamValues& p) { return std::make_unique<TangentialSpring>(p); }};
}

}  // namespace sinterdem
