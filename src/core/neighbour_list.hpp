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
// its Morton key (the occupied ones only are stored, see cell_table.hpp).
struct CellGrid {
    static constexpr int max_cells_per_axis = 1 << 21;  // 21 bits of a Morton key
    Vec3 origin = Vec3::Zero();
    double cell = 1.0;
    int nx = 1, ny = 1, nz = 1;
    // Added to a cell's coordinates in its key, not in its place: see
    // centre_top_split (the grid and its dense table keep their size).
    std::array<int, 3> key_shift{0, 0, 0};
    std::array<int, 3> cell_of(const Vec3& x) const;
    // The key of cell c of this grid, and the cell of such a key.
    std::uint64_t key(const std::array<int, 3>& c) const {
        return key_of({c[0] + key_shift[0], c[1] + key_shift[1], c[2] + key_shift[2]});
    }
    std::array<int, 3> cell_of_grid_key(std::uint64_t k) const {
        const std::array<int, 3> c = cell_of_key(k);
        return {c[0] - key_shift[0], c[1] - key_shift[1], c[2] - key_shift[2]};
    }
    // The Morton (Z-order) key of a cell; cells next to each other mostly have
    // keys close together.
    static std::uint64_t key_of(const std::array<int, 3>& c) {
        return spread_bits(static_cast<std::uint64_t>(c[0])) |
               spread_bits(static_cast<std::uint64_t>(c[1])) << 1 |
               spread_bits(static_cast<std::uint64_t>(c[2])) << 2;
    }
    // The cell of a key (key_of's inverse).
    static std::array<int, 3> cell_of_key(std::uint64_t key) {
        return {static_cast<int>(compact_bits(key)), static_cast<int>(compact_bits(key >> 1)),
                static_cast<int>(compact_bits(key >> 2))};
    }

  private:
    static std::uint64_t spread_bits(std::uint64_t v) {  // 21 bits -> every third bit
        v &= 0x1fffff;
        v = (v | v << 32) & 0x1f00000000ffffULL;
        v = (v | v << 16) & 0x1f0000ff0000ffULL;
        v = (v | v << 8) & 0x100f00f00f00f00fULL;
        v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
        v = (v | v << 2) & 0x1249249249249249ULL;
        return v;
    }
    static std::uint64_t compact_bits(std::uint64_t v) {  // every third bit -> 21 bits
        v &= 0x1249249249249249ULL;
        v = (v | v >> 2) & 0x10c30c30c30c30c3ULL;
        v = (v | v >> 4) & 0x100f00f00f00f00fULL;
        v = (v | v >> 8) & 0x1f0000ff0000ffULL;
        v = (v | v >> 16) & 0x1f00000000ffffULL;
        v = (v | v >> 32) & 0x1fffff;
        return v;
    }
};

// A grid covering every particle, with cells `min_cell` wide (wider only if an
// axis would need more than max_cells_per_axis cells).
CellGrid make_grid(const std::vector<Vec3>& x, double min_cell);

// Shifts the cells' keys along the axis of the Morton key's top bit, by whole
// cells (grid.key_shift), so that the plane where that bit turns on lies at
// the particles' median along it: the first half of the Morton order is then
// the particles on one side of a plane. Two threads split the order near its
// middle, and a plane crosses fewer pairs than the ragged edge of a Morton
// prefix (in the settled bed, a half of the order that was not one plane had
// 3400 listed pairs across it). A grid too small to be shifted so is left as it is. The order is
// the same for any thread count (the median is by count, not by measured time).
void centre_top_split(CellGrid& grid, const std::vector<Vec3>& x);

// The order that sorts particles along a Morton (Z-order) curve of the grid cells.
std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& x, const CellGrid& grid);

struct NeighbourList {
    std::vector<std::uint32_t> row;  // pairs of particle i are [row[i], row[i+1])
    std::vector<std::uint32_t> j;    // partner of each pair
    std::vector<std::uint32_t> i;    // owner of each pair

    std::size_t pairs() const { return j.size(); }
    // Rebuilds the list for particles in any order; in the grid's Morton order (as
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
    // wide ones after it.
    void build(const Particles& p, const CellGrid& grid, double skin, int threads,
               std::size_t rows_end = static_cast<std::size_t>(-1),
               const std::vector<double>& margin = {});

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
    void index_pairs();
};

}  // namespace sinterdem
