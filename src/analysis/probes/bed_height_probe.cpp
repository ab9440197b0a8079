// bed_height: the bed's height along -gravity (core/bed_height.hpp) and the
// particle count. Keys: quantile (default 0.99); min, max (the region the gauge
// sees, default all); max_speed (only particles slower than this, default all).
#include <sstream>
#include <tuple>

#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/bed_height.hpp"
#include "core/error.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class BedHeightProbe : public Probe {
  public:
    explicit BedHeightProbe(const TableReader& t) {
        gauge_.quantile = t.quantity("quantile", dim::none, 0.99);
        if (!(gauge_.quantile > 0 && gauge_.quantile <= 1))
            throw InputError(t.where("quantile") + ": must be in (0, 1]");
        if (t.has("min") || t.has("max")) std::tie(gauge_.lo, gauge_.hi) = t.box();
        gauge_.max_speed = t.quantity("max_speed", dim::velocity, gauge_.max_speed);
        if (!(gauge_.max_speed > 0)) throw InputError(t.where("max_speed") + ": must be > 0");
    }
    std::string header() const override { return "bed_height_m,particles"; }
    std::string row(const World& w) override {
        BedGauge g = gauge_;
        g.up = up_from_gravity(w.gravity);
        std::ostringstream out;
        out.precision(9);
        out << bed_height(w.particles, g) << "," << w.particles.size();
        return out.str();
    }

  private:
    BedGauge gauge_;
};

}  // namespace

ProbeInfo bed_height_probe_info() {
    return {"bed_height",
            "bed height along -gravity (quantile of the tops, default 0.99; min, max, max_speed) "
            "and particle count",
            [](const TableReader& t) { return std::make_unique<BedHeightProbe>(t); }};
}

}  // namespace sinterdem
