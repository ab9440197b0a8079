// voigt_normal: the Voigt (linear spring-dashpot) normal force.
//
//   F_n = K_n d + eta_n dd/dt                                  seed, Eq. (1)
//   eta_n = 2 sqrt(m* K_n) |ln e| / sqrt(pi^2 + ln^2 e)   when a restitution e is given
//
// With that damping a free binary collision rebounds with restitution e and lasts
// t_c = pi / sqrt(K_n/m* - (eta_n/2m*)^2), when the contact ends at d = 0 (the
// force may pull during the last part of the rebound: it is not clipped, so the
// analytic e holds). Parameters: stiffness K_n (N/m); damping eta_n (N s/m) or
// restitution e (-), one of the two. History: none. No force across a gap
// (d <= 0, the contacts a law with a reach also sees).
#include <cmath>
#include <numbers>
#include <sstream>

#include "contact/effect.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"

namespace sinterdem {
namespace {

class VoigtNormal : public Effect {
  public:
    explicit VoigtNormal(const ParamValues& p) : k_(p.number("stiffness")) {
        const bool has_damping = p.has("damping"), has_e = p.has("restitution");
        require(
            has_damping != has_e,
            "effect voigt_normal: give exactly one of damping (N s/m) or restitution (0 < e <= 1)");
        if (has_damping) {
            eta_ = p.number("damping");
        } else {
            const double l = std::log(p.number("restitution"));
            eta_per_sqrt_mk_ =
                2 * std::abs(l) / std::sqrt(std::numbers::pi * std::numbers::pi + l * l);
        }
    }

    void apply(ContactBatch& batch, const EffectContext&) const override {
        // With the damping given, eta_n is eta_ for every contact: the loop takes
        // no square root (eta_ + 0 * sqrt(m* K_n) is eta_, bit for bit).
        if (eta_per_sqrt_mk_ == 0)
            run<false>(batch);
        else
            run<true>(batch);
    }

    std::optional<double> normal_stiffness() const override { return k_; }

    std::optional<ContactTime> contact_time(double m_eff, double) const override {
        std::ostringstream cause;
        cause << "voigt_normal.stiffness = " << k_ << " N/m";
        return ContactTime{std::numbers::pi * std::sqrt(m_eff / k_), cause.str()};
    }

  private:
    template <bool from_restitution>
    void run(ContactBatch& b) const {
        // The parameters as locals and `ivdep`, as in tangential_spring: a store
        // to the batch may alias a member, which the loop then read again.
        const double kn = k_, eta_given = eta_, eta_per_sqrt_mk = eta_per_sqrt_mk_;
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            double eta = eta_given;
            // m* = 1/(1/m_i + 1/m_j), taken here: no other effect needs it.
            if constexpr (from_restitution)
                eta += eta_per_sqrt_mk * std::sqrt(1.0 / b.inv_mass_sum[k] * kn);
            // Across a gap (a law with a reach, ContactModel::reach) no force.
            const double fn_touching = kn * b.overlap[k] + eta * b.overlap_rate[k];
            const double fn = b.overlap[k] > 0 ? fn_touching : 0.0;
            b.fn_repulsive[k] = fn;
            b.kn[k] = kn;
            b.force.x[k] += fn * b.normal.x[k];
            b.force.y[k] += fn * b.normal.y[k];
            b.force.z[k] += fn * b.normal.z[k];
        }
    }

    double k_;
    double eta_ = 0;              // given damping
    double eta_per_sqrt_mk_ = 0;  // from restitution
};

}  // namespace

EffectInfo voigt_normal_info() {
    return {
        "voigt_normal",
        EffectStage::normal,
        "F_n = K_n d + eta_n dd/dt, eta_n given or 2 sqrt(m* K_n)|ln e|/sqrt(pi^2+ln^2 e)",
        "seed paper Eq. (1)",
        {ParamSpec::number("stiffness", dim::stiffness, {}, "normal spring K_n").at_least(0, true),
         ParamSpec::number("damping", dim::damping, {}, "normal dashpot eta_n")
             .at_least(0)
             .may_be_absent(),
         ParamSpec::number("restitution", dim::none, {}, "restitution coefficient e")
             .at_least(0, true)
             .at_most(1)
             .may_be_absent()},
        [](const ParamValues& p) { return std::make_unique<VoigtNormal>(p); }};
}

}  // namespace sinterdem
