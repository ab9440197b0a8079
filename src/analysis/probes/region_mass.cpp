// region_mass: the number and mass of particles whose centres lie in a box.
// Keys: min, max (m).
#include <sstream>
#include <tuple>

#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class RegionMass : public Probe {
  public:
    explicit RegionMass(const TableReader& t) { std::tie(lo_, hi_) = t.box(); }
    std::string header() const override { return "count,mass_kg"; }
    std::string row(const World& w) override {
        const auto& p = w.particles;
        std::size_t n = 0;
        double m = 0;
        for (std::size_t i = 0; i < p.size(); ++i)
            if (inside_box(p.x[i], lo_, hi_)) {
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
