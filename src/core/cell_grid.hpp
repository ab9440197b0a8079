#pragma once
// The cell grid that the neighbour list and the cell table are built over.
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace sinterdem {

// A grid of cubic cells over the particles' bounding box. A cell is known by
// its key (the occupied ones only are stored, see cell_table.hpp). The keys
// order the cells slice by slice across the grid's longest axis, row by row
// across the next, and along the shortest within a row (set by make_grid):
// sorted by key, the particles of a cell's 26 neighbours lie within about one
// slice of it in memory. A Morton (Z-order) key keeps most neighbours closer
// but puts some of them a large part of the domain away, wherever a cell
// boundary falls on a high bit of the key: the bench's bed of 1.1M spheres
// cost 1.31 to 1.43 times the 17k bed's per particle-step along it, against
// 1.22 to 1.33 in slices, in turn (tools/results/settled_bed.md).
struct CellGrid {
    static constexpr int max_cells_per_axis = 1 << 21;  // 21 bits of a key per axis
    Vec3 origin = Vec3::Zero();
    double cell = 1.0;
    int nx = 1, ny = 1, nz = 1;
    // The axes from the one that varies slowest along the keys to the fastest.
    std::array<int, 3> axes{0, 1, 2};
    std::array<int, 3> cell_of(const Vec3& x) const;
    // The key of cell c, and the cell of a key.
    std::uint64_t key(const std::array<int, 3>& c) const {
        return static_cast<std::uint64_t>(c[axis(0)]) << (2 * bits) |
               static_cast<std::uint64_t>(c[axis(1)]) << bits |
               static_cast<std::uint64_t>(c[axis(2)]);
    }
    std::array<int, 3> cell_of_key(std::uint64_t k) const {
        std::array<int, 3> c{};
        c[axis(0)] = static_cast<int>(k >> (2 * bits));
        c[axis(1)] = static_cast<int>((k >> bits) & mask);
        c[axis(2)] = static_cast<int>(k & mask);
        return c;
    }

  private:
    static constexpr int bits = 21;
    static constexpr std::uint64_t mask = (std::uint64_t{1} << bits) - 1;
    std::size_t axis(int k) const {
        return static_cast<std::size_t>(axes[static_cast<std::size_t>(k)]);
    }
};

// A grid covering every particle, with cells `min_cell` wide (wider only if an
// axis would need more than max_cells_per_axis cells), its keys slicing it
// across its longest axis (the first of x, y, z among equals) and along its
// shortest. Two threads split the particles' order near its middle: in slices,
// that is a plane across the longest axis, which crosses the fewest pairs.
CellGrid make_grid(const std::vector<Vec3>& x, double min_cell);

// The order that sorts particles by the key of their cell.
std::vector<std::uint32_t> cell_order(const std::vector<Vec3>& x, const CellGrid& grid);

}  // namespace sinterdem
