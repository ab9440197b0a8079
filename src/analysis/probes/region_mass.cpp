// region_mass: the number and mass of particles whose centres lie in a region,
// and the top of the highest (z + r), the height a heap reaches in it.
// Keys: shape = "box" (default: min, max, m) or "cylinder" (base, the centre
// of its bottom face, m; radius, m; height, m; its axis along z), as a lab
// weighs what lies on a round plate.
#include <cmath>
#include <sstream>
#include <tuple>

#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/error.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class RegionMass : public Probe {
  public:
    explicit RegionMass(const TableReader& t) {
        cylinder_ = t.choice("shape", {"box", "cylinder"}) == "cylinder";
        if (!cylinder_) {
            std::tie(lo_, hi_) = t.box();
            return;
        }
        base_ = t.vector("base", dim::length);
        radius_ = t.quantity("radius", dim::length);
        height_ = t.quantity("height", dim::length);
        if (!(radius_ > 0)) throw InputError(t.where("radius") + ": must be positive");
        if (!(height_ > 0)) throw InputError(t.where("height") + ": must be positive");
    }
    std::string header() const override { return "count,mass_kg,top_m"; }
    std::string row(const World& w) override {
        const auto& p = w.particles;
        std::size_t n = 0;
        double m = 0, top = NAN;
        for (std::size_t i = 0; i < p.size(); ++i)
            if (inside(p.x[i])) {
                ++n;
                m += p.mass(i);
                const double z = p.x[i].z() + p.radius[i];
                top = std::isnan(top) ? z : std::max(top, z);
            }
        std::ostringstream out;
        out.precision(9);
        out << n << "," << m << "," << top;
        return out.str();
    }

  private:
    bool inside(const Vec3& x) const {
        if (!cylinder_) return inside_box(x, lo_, hi_);
        const double dx = x.x() - base_.x(), dy = x.y() - base_.y(), dz = x.z() - base_.z();
        return dz >= 0 && dz <= height_ && dx * dx + dy * dy <= radius_ * radius_;
    }

    bool cylinder_ = false;
    Vec3 lo_, hi_, base_;
    double radius_ = 0, height_ = 0;
};

}  // namespace

ProbeInfo region_mass_info() {
    return {"region_mass",
            "number, mass and top (highest z + r) of the particles in a box (min, max) or a "
            "cylinder along z (shape = \"cylinder\": base, radius, height)",
            [](const TableReader& t) { return std::make_unique<RegionMass>(t); }};
}

}  // namespace sinterdem
