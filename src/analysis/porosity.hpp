#pragma once
// Porosity by the sub-cell method (the seed's section 3): a box is cut into
// cubic unit cells, each cell into cubic sub-cells; a sub-cell is solid when its
// centre lies in a particle, excluded when its centre lies in solid equipment
// (a ventilation bar), void otherwise. A cell's porosity is void / (void + solid).
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/particles.hpp"

namespace sinterdem {

struct SubcellGrid {
    Vec3 origin = Vec3::Zero();  // low corner of cell (0, 0, 0), m
    std::array<int, 3> cells{};  // unit cells along x, y, z
    double cell = 0.06;          // edge of a unit cell, m
    int subcells_per_cell = 30;  // along each edge (cell / sub-cell)

    double subcell() const { return cell / subcells_per_cell; }
    std::size_t cell_count() const {
        return static_cast<std::size_t>(cells[0]) * static_cast<std::size_t>(cells[1]) *
               static_cast<std::size_t>(cells[2]);
    }
    std::size_t cell_index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k) * static_cast<std::size_t>(cells[1]) +
                static_cast<std::size_t>(j)) *
                   static_cast<std::size_t>(cells[0]) +
               static_cast<std::size_t>(i);
    }
    Vec3 cell_centre(int i, int j, int k) const {
        return origin + cell * Vec3(i + 0.5, j + 0.5, k + 0.5);
    }
};

struct CellCount {
    std::uint32_t solid = 0;     // sub-cells whose centre is in a particle
    std::uint32_t excluded = 0;  // sub-cells whose centre is in equipment
    std::uint32_t total = 0;     // all sub-cells of the cell
    double porosity() const;     // void / (total - excluded); NaN when all excluded
};

// Returns true when a point lies in solid equipment.
using SolidTest = std::function<bool(const Vec3&)>;

// One count per cell, indexed by SubcellGrid::cell_index. `equipment` may be
// empty; `equipment_lo`/`equipment_hi` bound where it can return true.
std::vector<CellCount> subcell_porosity(const Particles& p, const SubcellGrid& grid,
                                        const SolidTest& equipment = {},
                                        const Vec3& equipment_lo = Vec3::Zero(),
                                        const Vec3& equipment_hi = Vec3::Zero());

}  // namespace sinterdem
