// centroid: the number of particles, their centre of mass and mean speed, over
// every particle or those whose centres lie in a box (optional min, max, m).
// Follows a slug, a pile or a single rolling sphere (its runout).
#include <sstream>
#include <tuple>

#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class Centroid : public Probe {
  public:
    explicit Centroid(const TableReader& t) {
        boxed_ = t.has("min") || t.has("max");
        if (boxed_) std::tie(lo_, hi_) = t.box();
    }
    std::string header() const override { return "count,x_m,y_m,z_m,mean_speed_m_s"; }
    std::string row(const World& w) override {
        const auto& p = w.particles;
        std::size_t n = 0;
        double m = 0, speed = 0;
        Vec3 x = Vec3::Zero();
        for (std::size_t i = 0; i < p.size(); ++i) {
            if (boxed_ && !inside_box(p.x[i], lo_, hi_)) continue;
            ++n;
            m += p.mass(i);
            x += p.mass(i) * p.x[i];
            speed += p.v[i].norm();
        }
        std::ostringstream out;
        out.precision(9);
        if (n == 0) {
            out << "0,nan,nan,nan,nan";
        } else {
            x /= m;
            out << n << "," << x.x() << "," << x.y() << "," << x.z() << ","
                << speed / static_cast<double>(n);
        }
        return out.str();
    }

  private:
    bool boxed_ = false;
    Vec3 lo_ = Vec3::Zero(), hi_ = Vec3::Zero();
};

}  // namespace

ProbeInfo centroid_info() {
    return {"centroid",
            "count, centre of mass and mean speed of the particles (in a box: min, max)",
            [](const TableReader& t) { return std::make_unique<Centroid>(t); }};
}

}  // namespace sinterdem
