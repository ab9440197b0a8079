// bed_height: the bed's height (core/bed_height.hpp) and the particle count.
// Keys: quantile (default 0.99).
#include <sstream>

#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/bed_height.hpp"
#include "core/error.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class BedHeightProbe : public Probe {
  public:
    explicit BedHeightProbe(const TableReader& t)
        : quantile_(t.quantity("quantile", dim::none, 0.99)) {
        if (!(quantile_ > 0 && quantile_ <= 1))
            throw InputError(t.where("quantile") + ": must be in (0, 1]");
    }
    std::string header() const override { return "bed_height_m,particles"; }
    std::string row(const World& w) override {
        std::ostringstream out;
        out.precision(9);
        out << bed_height(w.particles, quantile_) << "," << w.particles.size();
        return out.str();
    }

  private:
    double quantile_;
};

}  // namespace

ProbeInfo bed_height_probe_info() {
    return {"bed_height",
            "bed height (a quantile of particle tops, default 0.99) and particle count",
            [](const TableReader& t) { return std::make_unique<BedHeightProbe>(t); }};
}

}  // namespace sinterdem
