// adhesion: a constant attractive force along the centre line while touching,
// optionally built up over the time a contact rests.
//
//   F_adh = -F_0 n   for d > 0                                 seed, Eq. (3)
//   F_adh = -F_0 min(1, t_rest / t_build) n                    with build_time > 0
//
// It stands for the liquid bridges of the wet feed by a single number (seed,
// section 2.1). A resting free pair settles at d = F_0/K_n; an external pull
// larger than F_0 separates it.
//
// With build_time t_build > 0 the bridge needs time to form: t_rest is how long
// the contact has been at rest: its speed sqrt(v_t^2 + (R* w)^2), sliding and
// rolling (w: the relative rolling velocity), below rest_speed. A contact that moves faster is
// sheared and starts again from t_rest = 0 (a bridge breaks in a shear flow, and a grain that
// strikes or rolls over the heap's surface is not caught by it); a grain that comes to rest is held
// by F_0 after t_build. With t_build = 0 the force is the seed's, with no history. Parameters:
// force F_0 (N), build_time t_build (s), rest_speed (m/s). History: t_rest (1 double, with
// build_time > 0; its sign changes when i and j swap, as every history entry's must, so |t_rest| is
// the time).
#include <cmath>

#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class Adhesion : public Effect {
  public:
    explicit Adhesion(const ParamValues& p)
        : f0_(p.number("force")),
          build_time_(p.number("build_time")),
          rest_speed_(p.number("rest_speed")) {}

    int history_size() const override { return build_time_ > 0 ? 1 : 0; }

    void apply(ContactBatch& b, const EffectContext& ctx) const override {
        if (build_time_ > 0)
            built_up(b, ctx);
        else
            constant(b);
    }

  private:
    void constant(ContactBatch& b) const {
        // The force as a local and `ivdep`, as in tangential_spring.
        const double f0 = f0_;
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            add_attraction(b, k, b.overlap[k] > 0 ? f0 : 0.0);  // none across a gap
        }
    }

    void built_up(ContactBatch& b, const EffectContext& ctx) const {
        const double f0 = f0_, dt = ctx.step.dt, per_time = f0 / build_time_,
                     rest2 = rest_speed_ * rest_speed_;
        Lane& rest = b.history[static_cast<std::size_t>(ctx.history_offset)];
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            // The contact's speed, sliding and rolling, squared.
            const auto [wx, wy, wz] = rolling_velocity(b, k);
            const double r = b.r_eff[k];
            const double vt2 = b.v_tangential.x[k] * b.v_tangential.x[k] +
                               b.v_tangential.y[k] * b.v_tangential.y[k] +
                               b.v_tangential.z[k] * b.v_tangential.z[k];
            const double moving2 = vt2 + r * r * (wx * wx + wy * wy + wz * wz);
            const bool touching = b.overlap[k] > 0, at_rest = moving2 <= rest2;
            const double t = std::abs(rest[k]) + dt;
            const double sign = rest[k] < 0 ? -1.0 : 1.0;
            rest[k] = touching && at_rest ? sign * t : 0.0;
            const double built = per_time * t;
            const double f_rest = built < f0 ? built : f0;
            add_attraction(b, k, touching && at_rest ? f_rest : 0.0);
        }
    }

    double f0_, build_time_, rest_speed_;
};

}  // namespace

EffectInfo adhesion_info() {
    return {"adhesion",
            EffectStage::adhesion,
            "F = -F_0 n while d > 0; with build_time, -F_0 min(1, t_rest/t_build) n",
            "seed paper Eq. (3) and section 2.1; the build-up: a bridge forms at rest",
            {ParamSpec::number("force", dim::force, 0.0, "adhesion force F_0").at_least(0),
             ParamSpec::number("build_time", dim::time, 0.0,
                               "t_build: the force builds up over this time at rest (0: at once)")
                 .at_least(0),
             ParamSpec::number("rest_speed", dim::velocity, 0.01,
                               "a contact slower than this (sliding and rolling) is at rest")
                 .at_least(0, true)},
            [](const ParamValues& p) { return std::make_unique<Adhesion>(p); }};
}

}  // namespace sinterdem
