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
    // The longest axis slowest, the shortest fastest (stable among equals).
    const std::array<int, 3> n{g.nx, g.ny, g.nz};
    std::stable_sort(g.axes.begin(), g.axes.end(), [&](int a, int b) {
        return n[static_cast<std::size_t>(a)] > n[static_cast<std::size_t>(b)];
    });
    return g;
}

std::vector<std::uint32_t> cell_order(const std::vector<Vec3>& x, const CellGrid& grid) {
    std::vector<std::uint64_t> key(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) key[k] = grid.key(grid.cell_of(x[k]));
    std::vector<std::uint32_t> order(x.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    return order;
}

void NeighbourList::add_to_rows(std::vector<Pair> extra, std::vector<std::uint32_t>* old_of) {
    std::sort(extra.begin(), extra.end());
    const std::size_t n = row.size() - 1;
    std::vector<std::uint32_t> merged_row(n + 1, 0), merged;
    merged.reserve(j.size() + extra.size());
    if (old_of) {
        old_of->clear();
        old_of->reserve(j.size() + extra.size());
    }
    std::size_t e = 0;
    for (std::size_t a = 0; a < n; ++a) {
        const std::size_t e0 = e;
        while (e < extra.size() && extra[e].first == a) ++e;
        // Both runs are sorted by partner: merged, the row stays sorted.
        std::uint32_t o = row[a];
        const std::uint32_t own_end = row[a + 1];
        std::size_t from = e0;
        while (o != own_end || from != e) {
            const bool own = from == e || (o != own_end && j[o] < extra[from].second);
            merged.push_back(own ? j[o] : extra[from].second);
            if (old_of) old_of->push_back(own ? o : new_pair);
            if (own)
                ++o;
            else
                ++from;
        }
        merged_row[a + 1] = static_cast<std::uint32_t>(merged.size());
    }
    row.swap(merged_row);
    j.swap(merged);
}

void NeighbourList::add_pairs(std::vector<Pair> pairs, std::size_t n,
                              std::vector<std::uint32_t>& old_of) {
    row.resize(n + 1, row.empty() ? 0 : row.back());  // the new particles' rows, empty
    add_to_rows(std::move(pairs), &old_of);
    index_pairs();
}

void NeighbourList::index_pairs() {
    const std::size_t n = row.size() - 1;
    i.resize(j.size());
    for (std::size_t a = 0; a < n; ++a)
        for (std::uint32_t q = row[a]; q < row[a + 1]; ++q) i[q] = static_cast<std::uint32_t>(a);
}

void NeighbourList::build(const Particles& p, const CellGrid& grid, double skin, int threads,
                          std::size_t rows_end, const std::vector<double>& margin) {
    const std::size_t n = p.size();
    // The particles by cell: in_cell lists them sorted by cell key (the identity
    // when they are already in cell order), so each occupied cell is a run.
    std::vector<std::uint64_t> key(n);
    std::vector<std::uint32_t> in_cell(n);
    for (std::size_t k = 0; k < n; ++k) key[k] = grid.key(grid.cell_of(p.x[k]));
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
    const CellTable cells(key, grid);
    std::vector<std::uint64_t>().swap(key);

    // The old list is not needed any more: freeing it first lowers the peak memory.
    for (auto* old : {&j, &i}) std::vector<std::uint32_t>().swap(*old);

    // Margins (see the header): which particles are wide, and the reach a wide
    // one needs to look around it.
    const bool margins = !margin.empty();
    const double base = 0.5 * skin;
    std::vector<std::uint8_t> wide;
    double r_max = 0, m_max = base;
    if (margins) {
        wide.resize(n);
        for (std::size_t a = 0; a < n; ++a) {
            wide[a] = margin[a] > base;
            r_max = std::max(r_max, p.radius[a]);
            m_max = std::max(m_max, margin[a]);
        }
    }

    // Each chunk of rows lists the pairs of its range of i, in index order; a
    // wide particle's pairs with a partner before it that is not wide go to
    // `extra` as (partner, particle), for the partner's row. Several chunks per
    // thread, taken as the threads come free: a falling stream's particles are
    // wide and crowd one part of the order, so one range per thread left one
    // thread with most of the work.
    const std::size_t chunks = threads > 1 ? 8 * static_cast<std::size_t>(threads) : 1;
    std::vector<std::vector<std::uint32_t>> part_j(chunks);
    std::vector<std::vector<Pair>> part_extra(chunks);
    std::vector<std::uint32_t> count(n, 0);
    for_each_chunk(n, threads, chunks, [&](Range r, std::size_t chunk) {
        auto& out = part_j[chunk];
        auto& extra = part_extra[chunk];
        out.clear();
        extra.clear();
        std::vector<std::uint32_t> mine;
        // The runs of the 27 cells around the last particle's cell: particles
        // come cell by cell, so most particles reuse them.
        std::array<CellTable::Run, 27> around;
        int n_around = 0;
        std::array<int, 3> around_of = {-1, -1, -1};
        // The partners of a, a particle of margin skin / 2 (all when there are no
        // margins): those after it within the skin, not wide. Every candidate is
        // written and the count moves only for a partner, without a branch on
        // either test (a flowing case rebuilds every few tens of steps, and
        // those branches went either way).
        auto list_narrow = [&](std::size_t a, auto with_margins) {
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
                    unsigned take = static_cast<unsigned>(near) & static_cast<unsigned>(b > a);
                    if constexpr (decltype(with_margins)::value) take &= 1u ^ wide[b];
                    mine[found] = b;
                    found += take;
                }
            return found;
        };
        // The partners of a wide particle a: all within its reach in the cells
        // as far around as the widest partner needs.
        auto list_wide = [&](std::size_t a) {
            const auto c = grid.cell_of(p.x[a]);
            const Vec3 xa = p.x[a];
            const double ra = p.radius[a], ma = margin[a];
            const double reach_max = ra + r_max + ma + m_max;
            const int span = static_cast<int>(std::ceil(reach_max / grid.cell));
            const std::array<int, 3> lo = {std::max(0, c[0] - span), std::max(0, c[1] - span),
                                           std::max(0, c[2] - span)};
            const std::array<int, 3> hi = {std::min(grid.nx - 1, c[0] + span),
                                           std::min(grid.ny - 1, c[1] + span),
                                           std::min(grid.nz - 1, c[2] + span)};
            // How far x lies outside the cells [k, k] along axis e (0 inside).
            auto outside = [&](int e, int k) {
                const double cell_lo = grid.origin[e] + k * grid.cell;
                const double d = std::max(cell_lo - xa[e], xa[e] - (cell_lo + grid.cell));
                return d > 0 ? d : 0.0;
            };
            mine.clear();
            // Only the cells that reach: the corners of the block are farther (a
            // lookup each spared). A layer or a row of cells farther than the
            // reach is passed over whole: no cell in it is nearer.
            const double reach2 = reach_max * reach_max;
            for (int z = lo[2]; z <= hi[2]; ++z) {
                const double oz = outside(2, z);
                if (oz * oz >= reach2) continue;
                for (int y = lo[1]; y <= hi[1]; ++y) {
                    const double oy = outside(1, y);
                    if (oy * oy + oz * oz >= reach2) continue;
                    for (int x = lo[0]; x <= hi[0]; ++x) {
                        const double ox = outside(0, x);
                        if (ox * ox + oy * oy + oz * oz >= reach2) continue;
                        const auto run = cells.find(std::array<int, 3>{x, y, z});
                        for (std::uint32_t s = run.begin; s < run.end; ++s) {
                            const std::uint32_t b = in_cell[s];
                            const double reach = ra + p.radius[b] + ma + margin[b];
                            if (b == a || !((xa - p.x[b]).squaredNorm() < reach * reach)) continue;
                            if (b > a)
                                mine.push_back(b);
                            else if (!wide[b])
                                extra.push_back({b, static_cast<std::uint32_t>(a)});
                        }
                    }
                }
            }
            return mine.size();
        };
        for (std::size_t a = r.begin; a < std::min(r.end, rows_end); ++a) {
            std::size_t found = 0;
            if (margins && wide[a]) {
                found = list_wide(a);
            } else {
                const auto c = grid.cell_of(p.x[a]);
                if (c != around_of) {
                    around_of = c;
                    n_around = 0;
                    // In cell order, the cells with a lower key than a's hold
                    // only particles before a: such a cell is known by its key
                    // before the hash lookup, or, in a dense table, by its run.
                    const bool dense = cells.dense();
                    const std::uint64_t own_key = dense ? 0 : grid.key(c);
                    for (int dz = -1; dz <= 1; ++dz)
                        for (int dy = -1; dy <= 1; ++dy)
                            for (int dx = -1; dx <= 1; ++dx) {
                                const std::array<int, 3> nc = {c[0] + dx, c[1] + dy, c[2] + dz};
                                if (nc[0] < 0 || nc[1] < 0 || nc[2] < 0 || nc[0] >= grid.nx ||
                                    nc[1] >= grid.ny || nc[2] >= grid.nz)
                                    continue;
                                CellTable::Run run;
                                if (dense) {
                                    run = cells.find(nc);
                                    if (in_cell_order && run.end <= a) continue;
                                } else {
                                    const std::uint64_t k = grid.key(nc);
                                    if (in_cell_order && k < own_key) continue;
                                    run = cells.find(k);
                                }
                                if (run.begin < run.end) around[n_around++] = run;
                            }
                }
                found =
                    margins ? list_narrow(a, std::true_type{}) : list_narrow(a, std::false_type{});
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
        for (auto& part : part_j) {
            j.insert(j.end(), part.begin(), part.end());
            std::vector<std::uint32_t>().swap(part);
        }
    }
    std::vector<Pair> extra;
    for (auto& part : part_extra) extra.insert(extra.end(), part.begin(), part.end());
    if (!extra.empty()) add_to_rows(std::move(extra));
    index_pairs();
}

}  // namespace sinterdem
