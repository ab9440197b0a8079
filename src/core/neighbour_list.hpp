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

#include "core/cell_grid.hpp"
#include "core/vec3.hpp"

namespace sinterdem {

class Particles;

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
