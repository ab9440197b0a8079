// capillary_bridge: a pendular liquid bridge between two wet surfaces.
//
//   F = 2 pi R gamma cos(theta) / (1 + 2.1 S + 10 S^2),   S = (s / 2) sqrt(R / V)
//                                          Willett et al., Langmuir 16 (2000) 9396, Eq. (12)
//   s_c = (1 + theta / 2) V^(1/3)          Lian, Thornton and Adams, J. Colloid Interface
//                                          Sci. 161 (1993) 138: the rupture distance
//
// s = max(0, -d) is the gap between the surfaces (0 while they touch, where F
// is its largest, 2 pi R gamma cos(theta)); R = 2 R* is the Derjaguin radius
// (R for two equal spheres of radius R, 2R for a sphere on a wall, whose force
// at contact is then 4 pi R gamma cos(theta)). F pulls along the centre line.
//
// Hysteresis: a bridge forms when the surfaces touch and holds until the gap
// exceeds s_c; two surfaces that approach without touching feel nothing. So a
// bridge holds a resting flank together, while in a shear flow the bridges
// break as the grains part and form again only where they touch. The law's
// reach (ContactModel::reach) is s_c, so that the contacts across a gap up to
// s_c reach the law at all.
//
// Parameters: surface_tension gamma (N/m), contact_angle theta (rad, or deg),
// volume V of one bridge (m^3). gamma = 0 switches the bridge off (no reach,
// no force). History: 1 double, non-zero while the bridge stands (its sign
// changes when i and j swap, as every history entry's must).
#include <cmath>
#include <numbers>

#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class CapillaryBridge : public Effect {
  public:
    explicit CapillaryBridge(const ParamValues& p)
        : gamma_(p.number("surface_tension")),
          theta_(p.number("contact_angle")),
          volume_(p.number("volume")) {}

    int history_size() const override { return 1; }

    double reach() const override { return gamma_ > 0 ? rupture_distance() : 0.0; }

    void apply(ContactBatch& b, const EffectContext& ctx) const override {
        // Parameters as locals and `ivdep`, as in tangential_spring: the loop vectorises.
        const double force_per_r = 2 * std::numbers::pi * gamma_ * std::cos(theta_);
        const double inv_volume = 1.0 / volume_, s_c = rupture_distance();
        Lane& bridge = b.history[static_cast<std::size_t>(ctx.history_offset)];
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            const double d = b.overlap[k];
            const bool touching = d > 0;
            const double gap = touching ? 0.0 : -d;
            const bool stands = touching || (bridge[k] != 0 && gap < s_c);
            const double r = 2 * b.r_eff[k];  // Derjaguin radius
            const double s = 0.5 * gap * std::sqrt(r * inv_volume);
            const double f_gap = force_per_r * r / (1 + 2.1 * s + 10 * s * s);
            const double f = stands ? f_gap : 0.0;
            const double formed = bridge[k] != 0 ? bridge[k] : 1.0;
            bridge[k] = stands ? formed : 0.0;
            add_attraction(b, k, f);
        }
    }

  private:
    double rupture_distance() const {
        return (1 + 0.5 * theta_) * std::cbrt(volume_);
    }

    double gamma_, theta_, volume_;
};

}  // namespace

EffectInfo capillary_bridge_info() {
    return {"capillary_bridge",
            EffectStage::adhesion,
            "F = 2 pi R gamma cos(theta) / (1 + 2.1 S + 10 S^2), S = s/2 sqrt(R/V), R = 2 R*, "
            "formed on contact, broken at s_c = (1 + theta/2) V^(1/3)",
            "Willett et al. (2000) Eq. (12); rupture: Lian et al. (1993)",
            {ParamSpec::number("surface_tension", dim::stiffness, {},
                               "surface tension gamma of the liquid (N/m; 0: no bridge)")
                 .at_least(0),
             ParamSpec::number("contact_angle", dim::none, 0.0, "contact angle theta (rad, or deg)")
                 .at_least(0)
                 .at_most(1.5),
             ParamSpec::number("volume", dim::volume, {}, "liquid volume V of one bridge")
                 .at_least(0, true)},
            [](const ParamValues& p) { return std::make_unique<CapillaryBridge>(p); }};
}

}  // namespace sinterdem
