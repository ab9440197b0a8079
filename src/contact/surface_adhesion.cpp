// surface_adhesion: an attractive force that scales with the particle size.
//
//   F = -2 pi w R* n   for d > 0          Derjaguin, Muller and Toporov (1975):
//                                          the pull-off force of rigid spheres
//
// w is the work of adhesion (a surface energy, J/m^2 = N/m). Where adhesion's
// F_0 is one force for every size, this is one material property for every
// size: a pair of spheres of radius R feels pi w R, so against its weight the
// force falls as 1/R^2 (F_0 falls as 1/R^3). A capillary bridge at contact,
// 4 pi gamma cos(theta) R* (capillary_bridge), is this force with w = 2 gamma
// cos(theta); unlike the bridge it acts only while the surfaces touch. On a
// wall R* = R. Parameters: surface_energy w (J/m^2). History: none.
#include <numbers>

#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class SurfaceAdhesion : public Effect {
  public:
    explicit SurfaceAdhesion(const ParamValues& p)
        : per_radius_(2 * std::numbers::pi * p.number("surface_energy")) {}

    void apply(ContactBatch& b, const EffectContext&) const override {
        const double per_radius = per_radius_;  // a local and `ivdep`, as in adhesion
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            add_attraction(b, k, b.overlap[k] > 0 ? per_radius * b.r_eff[k] : 0.0);
        }
    }

  private:
    double per_radius_;  // 2 pi w
};

}  // namespace

EffectInfo surface_adhesion_info() {
    return {"surface_adhesion",
            EffectStage::adhesion,
            "F = -2 pi w R* n while d > 0",
            "Derjaguin, Muller and Toporov (1975), the pull-off force of rigid spheres",
            {ParamSpec::number("surface_energy", dim::stiffness, 0.0, "work of adhesion w (J/m^2)")
                 .at_least(0)},
            [](const ParamValues& p) { return std::make_unique<SurfaceAdhesion>(p); }};
}

}  // namespace sinterdem
