// porosity: the sub-cell porosity (analysis/porosity.hpp) of every unit cell of
// a grid, one CSV line per cell and sample. Keys: min (low corner of the grid,
// m), cells ([nx, ny, nz]), cell (edge of a unit cell, default 60 mm), subcell
// (edge of a sub-cell, default 2 mm; must divide the cell), solids (names of
// closed mesh walls whose volume is excluded, such as a ventilation bar).
#include <cmath>
#include <optional>
#include <sstream>

#include "analysis/porosity.hpp"
#include "analysis/probe.hpp"
#include "case/table_reader.hpp"
#include "core/error.hpp"
#include "core/world.hpp"
#include "mesh/inside_mesh.hpp"
#include "mesh/mesh_wall.hpp"

namespace sinterdem {
namespace {

struct Solid {
    const MeshWall* wall;
    InsideMesh inside;
};

class PorosityProbe : public Probe {
  public:
    explicit PorosityProbe(const TableReader& t) : where_(t.where("solids")) {
        grid_.origin = t.vector("min", dim::length);
        grid_.cell = t.quantity("cell", dim::length, 0.06);
        const double sub = t.quantity("subcell", dim::length, 0.002);
        if (!(grid_.cell > 0)) throw InputError(t.where("cell") + ": must be > 0");
        if (!(sub > 0) || sub > grid_.cell)
            throw InputError(t.where("subcell") + ": must be in (0, cell]");
        const double ratio = grid_.cell / sub;
        if (std::abs(ratio - std::round(ratio)) > 1e-6 * ratio)
            throw InputError(t.where("subcell") + ": must divide the cell edge (" +
                             std::to_string(ratio) + " sub-cells per edge)");
        grid_.subcells_per_cell = static_cast<int>(std::lround(ratio));
        const Vec3 n = t.vector("cells", dim::none);
        for (int d = 0; d < 3; ++d) {
            if (!(n[d] >= 1) || n[d] != std::round(n[d]) || n[d] > 1e4)
                throw InputError(t.where("cells") + ": three whole numbers >= 1, got " +
                                 std::to_string(n[d]));
            grid_.cells[static_cast<std::size_t>(d)] = static_cast<int>(n[d]);
        }
        const double subcells = static_cast<double>(grid_.cell_count()) * std::pow(ratio, 3);
        if (subcells > 2e9)
            throw InputError(t.where("cells") + ": " + std::to_string(subcells) +
                             " sub-cells is more than 2e9; use fewer cells or larger sub-cells");
        solid_names_ = t.words("solids");
    }

    void check(const World& w) override { resolve_solids(w); }

    std::string header() const override {
        return "i,j,k,x_m,y_m,z_m,porosity,solid_subcells,excluded_subcells,subcells";
    }

    std::string row(const World& w) override {
        resolve_solids(w);
        Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
        for (const auto& s : solids_) {
            const Pose& pose = s.wall->pose();
            for (const auto& corner : box_corners(s.inside.lo(), s.inside.hi())) {
                lo = lo.cwiseMin(pose.to_world(corner));
                hi = hi.cwiseMax(pose.to_world(corner));
            }
        }
        SolidTest in_equipment;
        if (!solids_.empty())
            in_equipment = [this](const Vec3& x) {
                for (const auto& s : solids_)
                    if (s.inside.contains(s.wall->pose().to_body(x))) return true;
                return false;
            };
        const auto counts = subcell_porosity(w.particles, grid_, in_equipment, lo, hi);
        std::ostringstream out;
        out.precision(6);
        bool first = true;
        for (int k = 0; k < grid_.cells[2]; ++k)
            for (int j = 0; j < grid_.cells[1]; ++j)
                for (int i = 0; i < grid_.cells[0]; ++i) {
                    const CellCount& c = counts[grid_.cell_index(i, j, k)];
                    const Vec3 x = grid_.cell_centre(i, j, k);
                    if (!first) out << "\n";
                    first = false;
                    out << i << "," << j << "," << k << "," << x.x() << "," << x.y() << "," << x.z()
                        << "," << c.porosity() << "," << c.solid << "," << c.excluded << ","
                        << c.total;
                }
        return out.str();
    }

  private:
    static std::array<Vec3, 8> box_corners(const Vec3& a, const Vec3& b) {
        std::array<Vec3, 8> c;
        for (int m = 0; m < 8; ++m)
            c[static_cast<std::size_t>(m)] =
                Vec3(m & 1 ? b.x() : a.x(), m & 2 ? b.y() : a.y(), m & 4 ? b.z() : a.z());
        return c;
    }

    void resolve_solids(const World& w) {
        if (solids_.size() == solid_names_.size()) return;
        for (const auto& name : solid_names_) {
            const MeshWall* found = nullptr;
            for (int k = 0; k < w.wall_count() && !found; ++k)
                if (w.wall(k).name() == name) found = dynamic_cast<const MeshWall*>(&w.wall(k));
            if (!found)
                throw InputError(where_ + ": \"" + name + "\" is not the name of a mesh wall");
            try {
                solids_.push_back({found, InsideMesh(found->mesh())});
            } catch (const InputError& e) {
                throw InputError(where_ + ": wall " + name + ": " + e.what());
            }
        }
    }

    SubcellGrid grid_;
    std::string where_;
    std::vector<std::string> solid_names_;
    std::vector<Solid> solids_;
};

}  // namespace

ProbeInfo porosity_probe_info() {
    return {"porosity",
            "sub-cell porosity of each unit cell of a grid (min, cells, cell, subcell, solids)",
            [](const TableReader& t) { return std::make_unique<PorosityProbe>(t); }};
}

}  // namespace sinterdem
