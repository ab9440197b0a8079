#pragma once
// Verlet neighbour list of particle pairs from a cell grid.
//
// Every pair (i, j) with i < j whose surfaces are closer than the skin is listed
// once, grouped by i (compressed rows), each row sorted by j. Each particle sums
// the forces of its pairs in this pair order on any thread count, which makes
// the force loop bitwise repeatable (see World::contact_forces).
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/vec3.hpp"

namespace sinterdem {

class Particles;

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

struct NeighbourList {
    std::vector<std::uint32_t> row;  // pairs of particle i are [row[i], row[i+1])
    std::vector<std::uint32_t> j;    // partner of each pair
    std::vector<std::uint32_t> i;    // owner of each pair

    std::size_t pairs() const { return j.size(); }
    // Rebuilds the list for particles in any order; in the grid's cell order (as
    // World::rebuild leaves them) it skips sorting them by cell. Particles from
    // index `rows_end` on get no rows of their own: they are still listed as
    // partners j of those before them (a decomposed world's ghosts, which
    // follow its own particles: a pair of two ghosts is no concern of this rank).
    //
    // Margins: with `margin` empty, a pair is listed when its surfaces are closer
    // than the skin. Otherwise margin[a] >= skin / 2 is the distance particle a
    // may drift before the next rebuild, and a pair is listed when its surfaces
    // are closer than margin[a] + margin[b]: no unlisted pair can touch while
    // each particle stays within its margin. The grid's cells stay as wide as
    // the reach of two particles of margin skin / 2; a particle with a wider one
    // ("wide", a fast particle) looks as many cells around it as its reach needs
    // and lists its pairs with all the others that are not wide, and with the
    // wide ones after it. `reach` widens every pair's test by that distance
    // (World::contact_reach: pairs that act across a gap); the grid's cells
    // must then be that much wider too.
    void build(const Particles& p, const CellGrid& grid, double skin, int threads,
               std::size_t rows_end = static_cast<std::size_t>(-1),
               const std::vector<double>& margin = {}, double reach = 0);

    using Pair = std::pair<std::uint32_t, std::uint32_t>;  // (i, j), i < j
    static constexpr std::uint32_t new_pair = ~std::uint32_t{0};
    // Adds pairs not listed yet, for particles now n in all (those past the
    // list's own have empty rows until then), each row kept sorted by j.
    // old_of[q] is then the index pair q had before, or new_pair.
    void add_pairs(std::vector<Pair> pairs, std::size_t n, std::vector<std::uint32_t>& old_of);

  private:
    // Adds pairs to the rows of their i, each row kept sorted by j (and, with
    // old_of, says where each pair was before).
    void add_to_rows(std::vector<Pair> extra, std::vector<std::uint32_t>* old_of = nullptr);
    // The owner of each pair, from row.
    void index_pairs(int threads = 1);
};

}  // namespace sinterdem
