#pragma once
// Verlet neighbour list of particle pairs from a cell grid.
//
// Every pair (i, j) with i < j whose surfaces are closer than the skin is listed
// once, grouped by i (compressed rows). A transposed index groups the same pairs
// by j, so that each particle can sum the forces of all its pairs in a fixed
// order on any thread: this is what makes the force loop bitwise repeatable.
#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace sinterdem {

class Particles;

struct CellGrid {
    Vec3 origin = Vec3::Zero();
    double cell = 1.0;
    int nx = 1, ny = 1, nz = 1;
    std::array<int, 3> cell_of(const Vec3& x) const;
};

// A grid covering every particle, with cells at least `min_cell` wide.
CellGrid make_grid(const std::vector<Vec3>& x, double min_cell);

// The order that sorts particles along a Morton (Z-order) curve of the grid cells.
std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& x, const CellGrid& grid);

struct NeighbourList {
    std::vector<std::uint32_t> row;  // pairs of particle i are [row[i], row[i+1])
    std::vector<std::uint32_t> j;    // partner of each pair
    std::vector<std::uint32_t> i;    // owner of each pair
    std::vector<std::uint32_t>
        trow;  // pairs where particle k is j: pair_by_j[trow[k] .. trow[k+1])
    std::vector<std::uint32_t> pair_by_j;

    std::size_t pairs() const { return j.size(); }
    // Rebuilds the list for particles already sorted along the grid's Morton curve.
    void build(const Particles& p, const CellGrid& grid, double skin, int threads);
};

}  // namespace sinterdem
