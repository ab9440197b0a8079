// rolling_friction: a torque against the relative rolling, at most Eq. (5).
//
//   R_r = -mu_r b |f_n| w/|w|   while rolling                 seed, Eq. (5)
//
// w is the relative angular velocity omega_i - omega_j less its twist about the
// normal; |f_n| is the law's limit force (see LimitForce). The lever b is
//   contact_radius:  b = sqrt(R* d), the radius of the contact surface (default:
//                    with the seed's mu_r = 4.0 only this gives sensible torques);
//   particle_radius: b = R*, the effective radius (R on a wall).
// A shape term mu_s R* (shape_coefficient, default 0) may be added to mu_r b:
// the cap is then (mu_r b + mu_s R*) |f_n|. With the contact-radius lever
// mu_r b grows with the overlap, so with the load and the adhesion that holds
// it; mu_s R* is the resistance of a grain that is not round (the lever of
// its flat facets, as the directional constant torque of Ai et al., Powder
// Technol. 206 (2011) 269, model A), a property of its shape alone.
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
// With at_rest = "none" there is no spring and no history: Eq. (5) against any
// rolling however slow, limited as above so that it never reverses w (LIGGGHTS's
// `rolling_friction cdt`, whose torque is a Coulomb dissipation where the
// spring's dashpot takes little from slow rocking; a sphere under a steady
// torque then creeps at about T dt / I*).
// LIGGGHTS's cdt itself: lever = "particle_radius", at_rest = "none", load =
// "elastic" (|f_n| is K_n d, the spring's force, where the law's limit force
// includes the dashpot) and limiter = "none" (the full torque even where it
// reverses w within the step), and direction = "whole_spin": LIGGGHTS turns
// the torque against omega_i - omega_j whole and drops its normal part, so a
// contact that twists as it rolls has a rolling torque smaller by |w| / |w +
// twist| (the default, "rolling", turns it against w alone).
// Parameters: coefficient mu_r (-), lever, at_rest, stiffness_ratio (-),
// damping_ratio (-), shape_coefficient mu_s (-), load, limiter, direction.
#include <cmath>
#include <numbers>
#include <sstream>
#include <string>

#include "contact/effect.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"

namespace sinterdem {
namespace {

class RollingFriction : public Effect {
  public:
    explicit RollingFriction(const ParamValues& p)
        : mu_r_(p.number("coefficient")),
          contact_lever_(p.word("lever") == "contact_radius"),
          spring_(p.word("at_rest") == "spring"),
          stiffness_ratio_(p.number("stiffness_ratio")),
          damping_ratio_(p.number("damping_ratio")),
          mu_s_(p.number("shape_coefficient")),
          elastic_load_(p.word("load") == "elastic"),
          limiter_(p.word("limiter") == "step"),
          whole_spin_(p.word("direction") == "whole_spin") {
        if (spring_ && whole_spin_)
            throw InputError(
                "rolling_friction.direction = \"whole_spin\" is a form of at_rest = \"none\" "
                "(LIGGGHTS's cdt): set at_rest = \"none\"");
        if (spring_ && !limiter_)
            throw InputError(
                "rolling_friction.limiter = \"none\" leaves the rolling spring's torque "
                "unlimited, which at_rest = \"spring\" does not allow: set at_rest = \"none\"");
        // The spring's parameters with no spring are a mistake, not a choice.
        for (const char* key : {"stiffness_ratio", "damping_ratio"})
            if (!spring_ && p.given(key))
                throw InputError(std::string("rolling_friction.") + key +
                                 " sets the rolling spring, which at_rest = \"none\" leaves out: "
                                 "remove it, or set at_rest = \"spring\"");
    }

    int history_size() const override { return spring_ ? 3 : 0; }

    void apply(ContactBatch& b, const EffectContext& ctx) const override {
        // The lever and the load are chosen once per batch, at compile time: the
        // contact radius costs a square root per contact, which the
        // particle_radius lever does not need, and a choice of load made in
        // the loop kept it from vectorising (the settled bed ran 1.5 times
        // slower, tools/results/settled_bed.md).
        if (elastic_load_)
            with_load<true>(b, ctx);
        else
            with_load<false>(b, ctx);
    }

    std::optional<ContactTime> contact_time(double m_eff, double kn) const override {
        // Rolling oscillation of a sphere on a wall: I = 2/5 m R^2 against k_r.
        if (!spring_ || stiffness_ratio_ <= 0 || kn <= 0) return {};
        std::ostringstream cause;
        cause << "rolling_friction.stiffness_ratio = " << stiffness_ratio_;
        return ContactTime{std::numbers::pi * std::sqrt(0.4 * m_eff / (stiffness_ratio_ * kn)),
                           cause.str()};
    }

  private:
    template <bool elastic>
    void with_load(ContactBatch& b, const EffectContext& ctx) const {
        if (spring_ && contact_lever_)
            run<true, elastic>(b, ctx);
        else if (spring_)
            run<false, elastic>(b, ctx);
        else if (contact_lever_)
            run_without_spring<true, elastic>(b, ctx);
        else
            run_without_spring<false, elastic>(b, ctx);
    }

    // Eq. (5)'s torque (mu_r b + mu_s R*) |f_n| of contact k (with mu_s = 0,
    // mu_r b |f_n| bit for bit).
    template <bool contact_lever, bool elastic>
    static double cap(const ContactBatch& b, int k, double mu_r, double mu_s, double w_adh) {
        const double r = b.r_eff[k];
        const double d = b.overlap[k] > 0 ? b.overlap[k] : 0.0;
        double lever = r;
        // (No contact surface across a gap, d <= 0: there f_n is zero too.)
        if constexpr (contact_lever) lever = std::sqrt(r * d);
        double load;
        if constexpr (elastic)
            load = b.kn[k] * d;
        else
            load = limit_normal_force(b.fn_repulsive[k], b.fn_adhesion[k], w_adh);
        return (mu_r * lever + mu_s * r) * load;
    }

    template <bool contact_lever, bool elastic>
    void run(ContactBatch& b, const EffectContext& ctx) const {
        // Parameters as locals and `ivdep`, as in tangential_spring: the loop vectorises.
        const double dt = ctx.step.dt, mu_r = mu_r_, mu_s = mu_s_, ratio = stiffness_ratio_,
                     damping = damping_ratio_;
        const double w_adh = adhesion_weight(ctx.limit_force), inv_dt = 1.0 / dt;
        // Divisions and square roots set the pace of this loop: each is taken
        // once per contact and reused as a product.
        auto [hx, hy, hz] = b.history_vector(ctx.history_offset);
        rotate_into_tangent_planes(b, hx, hy, hz);
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            const auto [wx, wy, wz] = rolling_velocity(b, k);
            double px = hx[k], py = hy[k], pz = hz[k];
            px += wx * dt;
            py += wy * dt;
            pz += wz * dt;
            const double r = b.r_eff[k], inertia = 1.0 / b.inv_inertia_sum[k];  // I*
            const double kr = ratio * b.kn[k] * r * r;
            const double eta = 2 * damping * std::sqrt(kr * inertia);
            double mx = -kr * px - eta * wx, my = -kr * py - eta * wy, mz = -kr * pz - eta * wz;
            const double m_max = cap<contact_lever, elastic>(b, k, mu_r, mu_s, w_adh);
            const double mn2 = mx * mx + my * my + mz * mz;
            const bool rolls = mn2 > m_max * m_max;
            // Rolling, the contact either stops within this step (it stops with no
            // torque stored in the spring, which would reverse w): |w| I*/dt, the
            // torque that stops it, is below the cap (compared squared); or it rolls
            // on at the cap, Eq. (5), -m_max w/|w|, with the spring reset to hold
            // it. With w = 0 the spring's torque is scaled to the cap: the cap is
            // m_max u/|u| with u = -w, or M. Every select below tests one
            // comparison of doubles: that is what vectorises.
            const double wn2 = wx * wx + wy * wy + wz * wz;
            const double stop_per_w = inertia * inv_dt;  // |M| that stops w within dt, per |w|
            const double stop2 = wn2 > 0 ? wn2 * (stop_per_w * stop_per_w) : HUGE_VAL;
            const bool stops = stop2 < m_max * m_max;
            const double ux = wn2 > 0 ? -wx : mx, uy = wn2 > 0 ? -wy : my, uz = wn2 > 0 ? -wz : mz;
            // |u|^2 as a sum (wn2 + 0 or 0 + mn2, the same value as a select):
            // over a select GCC took the root and the division of both.
            const double un2 = wn2 + (wn2 > 0 ? 0.0 : mn2);
            const double to_cap = m_max / std::sqrt(un2 > 0 ? un2 : 1.0);
            const double roll_x = stops ? -stop_per_w * wx : to_cap * ux;
            const double roll_y = stops ? -stop_per_w * wy : to_cap * uy;
            const double roll_z = stops ? -stop_per_w * wz : to_cap * uz;
            const double safe_kr = kr > 0 ? kr : 1.0;
            const double inv_kr = kr > 0 ? 1.0 / safe_kr : 0.0;
            const double roll_hx = stops ? 0.0 : -roll_x * inv_kr;
            const double roll_hy = stops ? 0.0 : -roll_y * inv_kr;
            const double roll_hz = stops ? 0.0 : -roll_z * inv_kr;
            mx = rolls ? roll_x : mx;
            my = rolls ? roll_y : my;
            mz = rolls ? roll_z : mz;
            // Across a gap (d <= 0) the cap and the torque are zero, and the
            // spring is let go.
            const bool touching = b.overlap[k] > 0;
            hx[k] = touching ? (rolls ? roll_hx : px) : 0.0;
            hy[k] = touching ? (rolls ? roll_hy : py) : 0.0;
            hz[k] = touching ? (rolls ? roll_hz : pz) : 0.0;
            b.torque_i.x[k] += mx;
            b.torque_i.y[k] += my;
            b.torque_i.z[k] += mz;
            b.torque_j.x[k] -= mx;
            b.torque_j.y[k] -= my;
            b.torque_j.z[k] -= mz;
        }
    }

    // at_rest = "none": Eq. (5) against any rolling, or the torque that stops it
    // within the step, whichever is smaller (the rolling branch of run()).
    template <bool contact_lever, bool elastic>
    void run_without_spring(ContactBatch& b, const EffectContext& ctx) const {
        const double dt = ctx.step.dt, mu_r = mu_r_, mu_s = mu_s_;
        const double w_adh = adhesion_weight(ctx.limit_force), inv_dt = 1.0 / dt;
        const bool limited = limiter_, whole = whole_spin_;
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            const auto [wx, wy, wz] = rolling_velocity(b, k);
            const double inertia = 1.0 / b.inv_inertia_sum[k];
            const double m_max = cap<contact_lever, elastic>(b, k, mu_r, mu_s, w_adh);
            const double wn2 = wx * wx + wy * wy + wz * wz;
            const double stop_per_w = inertia * inv_dt;
            // (With w = 0 both arms are 0.) Without the limiter the full torque
            // acts, however slowly the contact rolls.
            const bool stops = limited && wn2 * (stop_per_w * stop_per_w) < m_max * m_max;
            // The direction's norm: |w|, or the whole relative spin's.
            const double ox = b.omega_relative.x[k], oy = b.omega_relative.y[k],
                         oz = b.omega_relative.z[k];
            const double spin2 = whole ? ox * ox + oy * oy + oz * oz : wn2;
            const double to_cap = m_max / std::sqrt(spin2 > 0 ? spin2 : 1.0);
            const double per_w = stops ? stop_per_w : to_cap;
            b.torque_i.x[k] -= per_w * wx;
            b.torque_i.y[k] -= per_w * wy;
            b.torque_i.z[k] -= per_w * wz;
            b.torque_j.x[k] += per_w * wx;
            b.torque_j.y[k] += per_w * wy;
            b.torque_j.z[k] += per_w * wz;
        }
    }

    double mu_r_;
    bool contact_lever_, spring_;
    double stiffness_ratio_, damping_ratio_;
    double mu_s_;
    bool elastic_load_, limiter_, whole_spin_;
};

}  // namespace

EffectInfo rolling_friction_info() {
    return {"rolling_friction",
            EffectStage::rolling,
            "R_r = -(mu_r b + mu_s R*) |f_n| w/|w| while rolling; an elastic-plastic rolling "
            "spring at rest",
            "seed paper Eq. (5)",
            {ParamSpec::number("coefficient", dim::none, {}, "rolling friction mu_r").at_least(0),
             ParamSpec::choice("lever", {"contact_radius", "particle_radius"},
                               "b: contact radius sqrt(R* d), or effective radius R*"),
             ParamSpec::choice("at_rest", {"spring", "none"},
                               "below the cap: an elastic-plastic rolling spring, or none (the "
                               "cap against any rolling, as LIGGGHTS's cdt)"),
             ParamSpec::number("stiffness_ratio", dim::none, 0.25,
                               "rolling spring k_r = ratio K_n R*^2 (static branch)")
                 .at_least(0, true),
             ParamSpec::number("damping_ratio", dim::none, 0.3,
                               "rolling dashpot as a fraction of critical (static branch)")
                 .at_least(0),
             ParamSpec::number("shape_coefficient", dim::none, 0.0,
                               "mu_s: a shape term mu_s R* added to the lever mu_r b")
                 .at_least(0),
             ParamSpec::choice("load", {"limit", "elastic"},
                               "|f_n| of the cap: the law's limit force, or the spring's K_n d "
                               "(LIGGGHTS's cdt)"),
             ParamSpec::choice("limiter", {"step", "none"},
                               "at_rest = none: the torque kept from reversing w within a step, "
                               "or not (LIGGGHTS's cdt)"),
             ParamSpec::choice("direction", {"rolling", "whole_spin"},
                               "at_rest = none: against the rolling w, or against the whole "
                               "relative spin with the torque's normal part dropped (LIGGGHTS's "
                               "cdt)")},
            [](const ParamValues& p) { return std::make_unique<RollingFriction>(p); }};
}

}  // namespace sinterdem
