#pragma once
// The occupied cells of a grid, over the runs of a sorted key array. Only
// occupied cells take memory, so a grid may span a domain of any size with
// cells as small as the interaction range (a dense array of cells has to
// coarsen them when the particles spread over a wide floor, and each particle
// then tests hundreds of candidates). A cell is found by its key through
// a hash index; where the grid has few cells for its entries (a bed filling its
// box), through a dense array of the runs by cell as well, which spares a
// rebuild the key and the hash lookup of each of a sphere's 27 cells:
// with a sphere or two per cell, those took most of a list build's time (the
// pour case's builds took 40% fewer perf samples with the dense array).
#include <array>
#include <cstdint>
#include <vector>

#include "core/cell_grid.hpp"
#include "core/key_index.hpp"

namespace sinterdem {

class CellTable {
  public:
    struct Run {
        std::uint32_t begin = 0, end = 0;
    };
    // A dense array of cells is kept when the grid has at most this many cells
    // per entry (8 bytes each).
    static constexpr double dense_cells_per_entry = 16;
    static constexpr double occupied_bits_per_entry = 64;

    // keys[s] is the cell key, in `grid`, of the s-th entry of a list sorted by
    // key; the entries of one cell are then the run [begin, end) of equal keys.
    CellTable(const std::vector<std::uint64_t>& keys, const CellGrid& grid)
        : index_(count_runs(keys)), grid_(grid) {
        const double cells = static_cast<double>(grid.nx) * grid.ny * grid.nz;
        if (cells <= dense_cells_per_entry * static_cast<double>(keys.size()) + 64)
            dense_.assign(static_cast<std::size_t>(cells), Run{});
        else if (cells <= occupied_bits_per_entry * static_cast<double>(keys.size()) + 4096)
            occupied_.assign((static_cast<std::size_t>(cells) + 63) / 64, 0);
        for (std::size_t s = 0; s < keys.size();) {
            std::size_t e = s;
            while (e < keys.size() && keys[e] == keys[s]) ++e;
            index_.insert(keys[s], static_cast<std::uint32_t>(runs_.size()));
            runs_.push_back({static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(e)});
            if (!dense_.empty())
                dense_[linear(grid.cell_of_key(keys[s]))] = runs_.back();
            else if (!occupied_.empty()) {
                const std::size_t c = linear(grid.cell_of_key(keys[s]));
                occupied_[c / 64] |= std::uint64_t{1} << (c % 64);
            }
            s = e;
        }
        if (!dense_.empty()) place_empty_cells(static_cast<std::uint32_t>(keys.size()));
    }

    // The entries of the cell with this key (empty when the cell is not occupied).
    Run find(std::uint64_t key) const {
        const std::uint32_t k = index_.find(key);
        return k == KeyIndex::not_found ? Run{} : runs_[k];
    }
    bool dense() const { return !dense_.empty(); }
    // The same for the cell c of the grid (each coordinate in range).
    Run find(const std::array<int, 3>& c) const {
        if (!dense_.empty()) return dense_[linear(c)];
        if (!occupied_.empty()) {
            const std::size_t k = linear(c);
            if (!((occupied_[k / 64] >> (k % 64)) & 1)) return Run{};
        }
        return find(grid_.key(c));
    }

    // The entries of the cells c, c + e, ..., c + (hi - lo) e, where e steps
    // along the grid's fastest key axis and c's coordinate on it is lo (the
    // others as given): cells that follow each other in key order, so their
    // entries are one run. Two lookups for a row of cells, instead of one a
    // cell. Only with a dense array.
    Run row(std::array<int, 3> c, int lo, int hi) const {
        const std::size_t fast = static_cast<std::size_t>(grid_.axes[2]);
        c[fast] = lo;
        const std::uint32_t begin = dense_[linear(c)].begin;
        c[fast] = hi;
        return {begin, dense_[linear(c)].end};
    }

  private:
    // An empty cell's run is empty, at the place where the entries of the next
    // occupied cell in key order begin (the end of the entries when none
    // follows): a row's first cell then gives where its entries begin, and its
    // last where they end, occupied or not.
    void place_empty_cells(std::uint32_t entries) {
        const std::array<int, 3> size{grid_.nx, grid_.ny, grid_.nz};
        const auto axis = [&](int k) {
            return static_cast<std::size_t>(grid_.axes[static_cast<std::size_t>(k)]);
        };
        std::uint32_t next = entries;
        std::array<int, 3> c{};
        for (c[axis(0)] = size[axis(0)] - 1; c[axis(0)] >= 0; --c[axis(0)])
            for (c[axis(1)] = size[axis(1)] - 1; c[axis(1)] >= 0; --c[axis(1)])
                for (c[axis(2)] = size[axis(2)] - 1; c[axis(2)] >= 0; --c[axis(2)]) {
                    Run& r = dense_[linear(c)];
                    if (r.begin < r.end)
                        next = r.begin;
                    else
                        r = {next, next};
                }
    }
    static std::size_t count_runs(const std::vector<std::uint64_t>& keys) {
        std::size_t runs = 0;
        for (std::size_t s = 0; s < keys.size(); ++s) runs += s == 0 || keys[s] != keys[s - 1];
        return runs;
    }
    std::size_t linear(const std::array<int, 3>& c) const {
        return (static_cast<std::size_t>(c[2]) * static_cast<std::size_t>(grid_.ny) +
                static_cast<std::size_t>(c[1])) *
                   static_cast<std::size_t>(grid_.nx) +
               static_cast<std::size_t>(c[0]);
    }
    KeyIndex index_;
    std::vector<Run> runs_;
    CellGrid grid_;           // its size and key shift
    std::vector<Run> dense_;  // the run of each cell (an empty one if not occupied), if kept
    // Otherwise, while the grid has at most occupied_bits_per_entry cells per
    // entry (8 bytes an entry), one bit per cell: occupied or not. In a dilute
    // cloud (a hopper's fill falling, a few percent of the cells occupied)
    // most of a sphere's 27 cells are empty, and the bit spares their hash
    // lookups.
    std::vector<std::uint64_t> occupied_;
};

}  // namespace sinterdem
