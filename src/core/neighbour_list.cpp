#include "core/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/cell_table.hpp"
#include "core/parallel.hpp"
#include "core/particles.hpp"

namespace sinterdem {

std::array<int, 3> CellGrid::cell_of(const Vec3& x) const {
    auto c = [&](int k, int n) {
        const int v = static_cast<int>(std::floor((x[k] - origin[k]) / cell));
        return std::clamp(v, 0, n - 1);
    };
    return {c(0, nx), c(1, ny), c(2, nz)};
}

CellGrid make_grid(const std::vector<Vec3>& x, double min_cell) {
    CellGrid g;
    g.cell = min_cell;
    if (x.empty()) return g;
    Vec3 lo = x[0], hi = x[0];
    for (const auto& p : x) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
    }
    // Only occupied cells take memory, so the cells stay as small as the reach
    // however far the particles spread; a particle flying off to an absurd
    // distance only coarsens them once an axis runs out of key bits.
    const Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(min_cell));
    while ((extent / g.cell).maxCoeff() + 2 > CellGrid::max_cells_per_axis) g.cell *= 2;
    g.origin = lo;
    g.nx = static_cast<int>(std::ceil(extent.x() / g.cell)) + 1;
    g.ny = static_cast<int>(std::ceil(extent.y() / g.cell)) + 1;
    g.nz = static_cast<int>(std::ceil(extent.z() / g.cell)) + 1;
    return g;
}

std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& x, const CellGrid& grid) {
    std::vector<std::uint64_t> key(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) key[k] = CellGrid::key_of(grid.cell_of(x[k]));
    std::vector<std::uint32_t> order(x.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    return order;
}

void NeighbourList::build(const Particles& p, const CellGrid& grid, double skin, int threads,
                          std::size_t rows_end) {
    const std::size_t n = p.size();
    // The particles by cell: in_cell lists them sorted by cell key (the identity
    // when they are already in Morton order), so each occupied cell is a run.
    std::vector<std::uint64_t> key(n);
    std::vector<std::uint32_t> in_cell(n);
    for (std::size_t k = 0; k < n; ++k) key[k] = CellGrid::key_of(grid.cell_of(p.x[k]));
    std::iota(in_cell.begin(), in_cell.end(), 0u);
    // In cell order (as World::rebuild leaves them, without ghosts) a cell with
    // a lower key holds only particles before any of a cell with a higher one,
    // so a particle's partners after it lie in its own cell and the neighbours
    // with higher keys: the others are not looked up (half the lookups and
    // half the distances of a rebuild).
    const bool in_cell_order = std::is_sorted(key.begin(), key.end());
    if (!in_cell_order) {
        std::stable_sort(in_cell.begin(), in_cell.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
        std::vector<std::uint64_t> sorted(n);
        for (std::size_t s = 0; s < n; ++s) sorted[s] = key[in_cell[s]];
        key.swap(sorted);
    }
    const CellTable cells(key);
    std::vector<std::uint64_t>().swap(key);

    // The old list is not needed any more: freeing it first lowers the peak memory.
    for (auto* old : {&j, &i, &pair_by_j}) std::vector<std::uint32_t>().swap(*old);

    // Each thread lists the pairs of its own range of i, in index order.
    std::vector<std::vector<std::uint32_t>> part_j(static_cast<std::size_t>(threads));
    std::vector<std::uint32_t> count(n, 0);
    for_each_range(n, threads, [&](Range r, int t) {
        auto& out = part_j[static_cast<std::size_t>(t)];
        out.clear();
        std::vector<std::uint32_t> mine;
        // The runs of the 27 cells around the last particle's cell: particles
        // come cell by cell, so most particles reuse them.
        std::array<CellTable::Run, 27> around;
        int n_around = 0;
        std::array<int, 3> around_of = {-1, -1, -1};
        for (std::size_t a = r.begin; a < std::min(r.end, rows_end); ++a) {
            const auto c = grid.cell_of(p.x[a]);
            if (c != around_of) {
                around_of = c;
                n_around = 0;
                const std::uint64_t own_key = CellGrid::key_of(c);
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dy = -1; dy <= 1; ++dy)
                        for (int dx = -1; dx <= 1; ++dx) {
                            const std::array<int, 3> nc = {c[0] + dx, c[1] + dy, c[2] + dz};
                            if (nc[0] < 0 || nc[1] < 0 || nc[2] < 0 || nc[0] >= grid.nx ||
                                nc[1] >= grid.ny || nc[2] >= grid.nz)
                                continue;
                            const std::uint64_t k = CellGrid::key_of(nc);
                            if (in_cell_order && k < own_key) continue;
                            const auto run = cells.find(k);
                            if (run.begin < run.end) around[n_around++] = run;
                        }
            }
            // Every candidate is written and the count moves only for a partner,
            // without a branch on either test (a flowing case rebuilds every few
            // tens of steps, and those branches went either way).
            std::size_t candidates = 0;
            for (int k = 0; k < n_around; ++k) candidates += around[k].end - around[k].begin;
            mine.resize(candidates);
            std::size_t found = 0;
            const Vec3 xa = p.x[a];
            const double ra = p.radius[a];
            for (int k = 0; k < n_around; ++k)
                for (std::uint32_t s = around[k].begin; s < around[k].end; ++s) {
                    const std::uint32_t b = in_cell[s];
                    const double reach = ra + p.radius[b] + skin;
                    const bool near = (xa - p.x[b]).squaredNorm() < reach * reach;
                    mine[found] = b;
                    found += static_cast<std::size_t>(near & (b > a));
                }
            std::sort(mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(found));
            count[a] = static_cast<std::uint32_t>(found);
            out.insert(out.end(), mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(found));
        }
    });
    row.assign(n + 1, 0);
    for (std::size_t a = 0; a < n; ++a) row[a + 1] = row[a] + count[a];
    if (part_j.size() == 1) {
        j.swap(part_j[0]);  // one thread: no second copy of the list
    } else {
        j.clear();
        j.reserve(row[n]);
        for (auto& part : part_j) j.insert(j.end(), part.begin(), part.end());
    }
    i.resize(j.size());
    for (std::size_t a = 0; a < n; ++a)
        for (std::uint32_t q = row[a]; q < row[a + 1]; ++q) i[q] = static_cast<std::uint32_t>(a);

    trow.assign(n + 1, 0);
    for (auto b : j) ++trow[b + 1];
    std::partial_sum(trow.begin(), trow.end(), trow.begin());
    pair_by_j.resize(j.size());
    std::vector<std::uint32_t> fill(trow.begin(), trow.end() - 1);
    for (std::uint32_t q = 0; q < j.size(); ++q) pair_by_j[fill[j[q]]++] = q;
}

}  // namespace sinterdem
