// angle_of_repose: the heap's angle on a round pedestal (analysis/angle_of_repose.hpp):
// mean and spread over `directions`, and the four sides.
// Keys: axis (a point on the pipe's axis, m), top (z of the pipe's top, m),
// rim_radius (m), max_height (m above the top, default 2 rim radii), directions (default 36),
// apex_fraction and toe_fraction (the flank's fit window, fractions of the rim
// radius, default 0.2 and 0.9), bin_width (m; default 0: the heap's mean diameter).
#include <cmath>
#include <sstream>

#include "analysis/angle_of_repose.hpp"
#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/error.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

class AngleOfReposeProbe : public Probe {
  public:
    explicit AngleOfReposeProbe(const TableReader& t) {
        heap_.axis_point = t.vector("axis", dim::length);
        heap_.top = t.quantity("top", dim::length);
        heap_.rim_radius = t.quantity("rim_radius", dim::length);
        if (!(heap_.rim_radius > 0)) throw InputError(t.where("rim_radius") + ": must be positive");
        heap_.max_height = t.quantity("max_height", dim::length, 0.0);
        if (!(heap_.max_height >= 0)) throw InputError(t.where("max_height") + ": must be >= 0");
        const auto n = t.integer("directions", 36);
        if (n < 4 || n > 3600) throw InputError(t.where("directions") + ": must be 4 to 3600");
        options_.directions = static_cast<int>(n);
        // The flank's fit window, as fractions of the rim radius, and the
        // outline's bin width: how a lab reads the side of its heap.
        options_.apex_fraction = t.quantity("apex_fraction", dim::none, options_.apex_fraction);
        options_.toe_fraction = t.quantity("toe_fraction", dim::none, options_.toe_fraction);
        if (!(0 <= options_.apex_fraction && options_.apex_fraction < options_.toe_fraction &&
              options_.toe_fraction <= 1))
            throw InputError(t.where("toe_fraction") +
                             ": the fit window needs 0 <= apex_fraction < toe_fraction <= 1");
        options_.bin_width = t.quantity("bin_width", dim::length, 0.0);
        if (!(options_.bin_width >= 0))
            throw InputError(t.where("bin_width") + ": must be >= 0 (0: the mean diameter)");
    }
    std::string header() const override {
        return "angle_deg,spread_deg,side_x_deg,side_y_deg,side_minus_x_deg,side_minus_y_deg,heap_"
               "particles,apex_angle_deg";
    }
    std::string row(const World& w) override {
        const AngleOfRepose a = angle_of_repose(w.particles, heap_, options_);
        std::ostringstream out;
        out.precision(5);
        if (!a.valid) {
            out << "nan,nan,nan,nan,nan,nan," << a.heap_particles << "," << a.apex_deg;
            return out.str();
        }
        out << a.mean_deg << "," << a.spread_deg;
        for (double s : a.sides_deg) out << "," << s;
        out << "," << a.heap_particles << "," << a.apex_deg;
        return out.str();
    }

  private:
    HeapGeometry heap_;
    AngleOfReposeOptions options_;
};

}  // namespace

ProbeInfo angle_of_repose_probe_info() {
    return {"angle_of_repose",
            "angle of a heap on a pipe (axis, top, rim_radius): mean, spread and four sides of the "
            "flank fit, and the rim-to-top angle atan(H/R)",
            [](const TableReader& t) { return std::make_unique<AngleOfReposeProbe>(t); }};
}

}  // namespace sinterdem
