// region_mass: the number and mass of particles whose centres lie in a box.
// Keys: min, max (m).
#include <sstream>

#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/error.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class RegionMass : public Probe {
  public:
    explicit RegionMass(const TableReader& t)
        : lo_(t.vector("min", dim::length)), hi_(t.vector("max", dim::length)) {
        if (!((hi_ - lo_).array() > 0).all())
            throw InputError(t.where("max") + ": must exceed min in x, y and z");
    }
    std::string header() const override { return "count,mass_kg"; }
    std::string row(const World& w) override {
        const auto& p = w.particles;
        std::size_t n = 0;
        double m = 0;
        for (std::size_t i = 0; i < p.size(); ++i)
            if (((p.x[i] - lo_).array() >= 0).all() && ((hi_ - p.x[i]).array() >= 0).all()) {
                ++n;
                m += p.mass(i);
            }
        std::ostringstream out;
        out.precision(9);
        out << n << "," << m;
        return out.str();
    }

  private:
    Vec3 lo_, hi_;
};

}  // namespace

ProbeInfo region_mass_info() {
    return {"region_mass", "number and mass of particles in a box (min, max)",
            [](const TableReader& t) { return std::make_unique<RegionMass>(t); }};
}

}  // namespace sinterdem
