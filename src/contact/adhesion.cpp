// adhesion: a constant attractive force along the centre line while touching.
//
//   F_adh = -F_0 n   for d > 0                                 seed, Eq. (3)
//
// It stands for the liquid bridges of the wet feed by a single number (seed,
// section 2.1). A resting free pair settles at d = F_0/K_n; an external pull
// larger than F_0 separates it. Parameters: force F_0 (N). History: none.
#include "contact/effect.hpp"
#include "contact/registry.hpp"

namespace sinterdem {
namespace {

class Adhesion : public Effect {
  public:
    explicit Adhesion(const ParamValues& p) : f0_(p.number("force")) {}

    void apply(ContactBatch& b, const EffectContext&) const override {
        // The force as a local and `ivdep`, as in tangential_spring.
        const double f0 = f0_;
        const int n = b.size;
#pragma GCC ivdep
        for (int k = 0; k < n; ++k) {
            const double f = b.overlap[k] > 0 ? f0 : 0.0;  // none across a gap
            b.fn_adhesion[k] += f;
            b.force.x[k] -= f * b.normal.x[k];
            b.force.y[k] -= f * b.normal.y[k];
            b.force.z[k] -= f * b.normal.z[k];
        }
    }

  private:
    double f0_;
};

}  // namespace

EffectInfo adhesion_info() {
    return {"adhesion",
            EffectStage::adhesion,
            "F = -F_0 n while d > 0",
            "seed paper Eq. (3) and section 2.1",
            {ParamSpec::number("force", dim::force, 0.0, "adhesion force F_0").at_least(0)},
            [](const ParamValues& p) { return std::make_unique<Adhesion>(p); }};
}

}  // namespace sinterdem
