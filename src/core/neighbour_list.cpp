#include "core/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/cell_table.hpp"
#include "core/particles.hpp"
#include "core/thread_ranges.hpp"

namespace sinterdem {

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

void NeighbourList::index_pairs(int threads) {
    const std::size_t n = row.size() - 1;
    i.resize(j.size());
    const std::size_t chunks = chunks_for(threads);
    for_each_chunk(n, threads, chunks, [&](Range r, std::size_t) {
        for (std::size_t a = r.begin; a < r.end; ++a)
            std::fill(i.begin() + row[a], i.begin() + row[a + 1], static_cast<std::uint32_t>(a));
    });
}

void NeighbourList::build(const Particles& p, const CellGrid& grid, double skin, int threads,
                          std::size_t rows_end, const std::vector<double>& margin, double reach) {
    const std::size_t n = p.size();
    // The particles by cell: in_cell lists them sorted by cell key (the identity
    // when they are already in cell order), so each occupied cell is a run.
    const std::size_t chunks = chunks_for(threads);
    std::vector<std::uint64_t> key(n);
    std::vector<std::uint32_t> in_cell(n);
    for_each_chunk(n, threads, chunks, [&](Range r, std::size_t) {
        for (std::size_t k = r.begin; k < r.end; ++k) key[k] = grid.key(grid.cell_of(p.x[k]));
    });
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
    // The grid's axes from the slowest along the keys to the fastest, and its size.
    const std::size_t slow = static_cast<std::size_t>(grid.axes[0]),
                      mid = static_cast<std::size_t>(grid.axes[1]),
                      fast = static_cast<std::size_t>(grid.axes[2]);
    const std::array<int, 3> size{grid.nx, grid.ny, grid.nz};
    // Adds to `runs` the entries of the cells nc with their coordinate along
    // the fastest axis in [w_lo, w_hi], leaving out those that end at or
    // before entry `first` and the cells with a key below `min_key` (whose
    // entries, in cell order, lie before it): with a dense table one run for
    // the row (two lookups), without, a hash lookup per cell.
    auto add_row = [&](std::vector<CellTable::Run>& runs, std::array<int, 3> nc, int w_lo, int w_hi,
                       std::uint32_t first = 0, std::uint64_t min_key = 0) {
        auto add = [&](const CellTable::Run& run) {
            if (run.begin < run.end && run.end > first) runs.push_back(run);
        };
        if (cells.dense()) {
            add(cells.row(nc, w_lo, w_hi));
            return;
        }
        for (nc[fast] = w_lo; nc[fast] <= w_hi; ++nc[fast])
            if (grid.key(nc) >= min_key) add(cells.find(nc));
    };
    std::vector<std::vector<std::uint32_t>> part_j(chunks);
    std::vector<std::vector<Pair>> part_extra(chunks);
    std::vector<std::uint32_t> count(n, 0);
    for_each_chunk(n, threads, chunks, [&](Range r, std::size_t chunk) {
        // The chunk's lists are its own until it is done: part_j's vectors lie
        // side by side, and each insert writes its vector's end, so through
        // part_j[chunk] the two cores wrote one cache line in turn, for every
        // particle (in the charging case, 8% of the list build's samples, on
        // the load after it).
        std::vector<std::uint32_t> out;
        std::vector<Pair> extra;
        std::vector<std::uint32_t> mine;
        // The runs of the cells around the last particle's cell, a row of
        // three cells along the fastest key axis at a time: particles come
        // cell by cell, so most particles reuse them.
        std::vector<CellTable::Run> around;
        std::array<int, 3> around_of = {-1, -1, -1};
        // The partners of a, a particle of margin skin / 2 (all when there are no
        // margins): those after it within the skin, not wide. Every candidate is
        // written and the count moves only for a partner, without a branch on
        // either test (a flowing case rebuilds every few tens of steps, and
        // those branches went either way).
        auto list_narrow = [&](std::size_t a, auto with_margins) {
            std::size_t candidates = 0;
            for (const auto& run : around) candidates += run.end - run.begin;
            mine.resize(candidates);
            std::size_t found = 0;
            const Vec3 xa = p.x[a];
            const double ra = p.radius[a];
            for (const auto& run : around)
                for (std::uint32_t s = run.begin; s < run.end; ++s) {
                    const std::uint32_t b = in_cell[s];
                    const double within = ra + p.radius[b] + reach + skin;
                    const bool near = (xa - p.x[b]).squaredNorm() < within * within;
                    unsigned take = static_cast<unsigned>(near) & static_cast<unsigned>(b > a);
                    if constexpr (decltype(with_margins)::value) take &= 1u ^ wide[b];
                    mine[found] = b;
                    found += take;
                }
            return found;
        };
        // The partners of a wide particle a: all within its reach in the cells
        // as far around as the widest partner needs. The cells' runs are
        // gathered first, then every candidate is tested without a branch, as
        // in list_narrow (a falling stream's particles are wide, and each looks
        // at a few hundred candidates: with a push per partner, the loop kept
        // its counters on the stack).
        std::vector<CellTable::Run> runs;
        std::vector<std::uint32_t> before;  // partners before a that are not wide
        auto list_wide = [&](std::size_t a) {
            const auto c = grid.cell_of(p.x[a]);
            const Vec3 xa = p.x[a];
            const double ra = p.radius[a], ma = margin[a];
            const double reach_max = ra + r_max + reach + ma + m_max;
            const int span = static_cast<int>(std::ceil(reach_max / grid.cell));
            const std::array<int, 3> lo = {std::max(0, c[0] - span), std::max(0, c[1] - span),
                                           std::max(0, c[2] - span)};
            const std::array<int, 3> hi = {std::min(size[0] - 1, c[0] + span),
                                           std::min(size[1] - 1, c[1] + span),
                                           std::min(size[2] - 1, c[2] + span)};
            // How far x lies outside the cells [k, k] along axis e (0 inside).
            auto outside = [&](std::size_t e, int k) {
                const double cell_lo = grid.origin[e] + k * grid.cell;
                const double d = std::max(cell_lo - xa[e], xa[e] - (cell_lo + grid.cell));
                return d > 0 ? d : 0.0;
            };
            // Only the cells that reach: the corners of the block are farther (a
            // lookup each spared). A layer or a row of cells farther than the
            // reach is passed over whole: no cell in it is nearer. Along the
            // fastest axis, the cells within reach are one row of them.
            const double reach2 = reach_max * reach_max;
            runs.clear();
            std::array<int, 3> nc{};
            for (nc[slow] = lo[slow]; nc[slow] <= hi[slow]; ++nc[slow]) {
                const double os = outside(slow, nc[slow]);
                if (os * os >= reach2) continue;
                for (nc[mid] = lo[mid]; nc[mid] <= hi[mid]; ++nc[mid]) {
                    const double om = outside(mid, nc[mid]);
                    const double rest2 = reach2 - os * os - om * om;
                    if (!(rest2 > 0)) continue;
                    // The cells of the row that come closer than the rest of
                    // the reach (widened by a hair: a cell too many costs a few
                    // tests, one too few a pair).
                    const double half = std::sqrt(rest2) * (1 + 1e-9);
                    auto at = [&](double v) {
                        return static_cast<int>(std::floor((v - grid.origin[fast]) / grid.cell));
                    };
                    const int w_lo = std::max(lo[fast], at(xa[fast] - half));
                    const int w_hi = std::min(hi[fast], at(xa[fast] + half));
                    if (w_lo <= w_hi) add_row(runs, nc, w_lo, w_hi);
                }
            }
            std::size_t candidates = 0;
            for (const auto& run : runs) candidates += run.end - run.begin;
            mine.resize(candidates);
            before.resize(candidates);
            std::size_t found = 0, found_before = 0;
            const auto self = static_cast<std::uint32_t>(a);
            for (const auto& run : runs)
                for (std::uint32_t s = run.begin; s < run.end; ++s) {
                    const std::uint32_t b = in_cell[s];
                    const double within = ra + p.radius[b] + reach + ma + margin[b];
                    const auto near =
                        static_cast<unsigned>((xa - p.x[b]).squaredNorm() < within * within);
                    mine[found] = b;
                    found += near & static_cast<unsigned>(b > self);
                    before[found_before] = b;
                    found_before += near & static_cast<unsigned>(b < self) & (1u ^ wide[b]);
                }
            for (std::size_t k = 0; k < found_before; ++k) extra.push_back({before[k], self});
            return found;
        };
        for (std::size_t a = r.begin; a < std::min(r.end, rows_end); ++a) {
            std::size_t found = 0;
            if (margins && wide[a]) {
                found = list_wide(a);
            } else {
                const auto c = grid.cell_of(p.x[a]);
                if (c != around_of) {
                    around_of = c;
                    around.clear();
                    // In cell order, the entries of a cell with a lower key
                    // than a's all lie before a: such a cell is known by its
                    // key before the hash lookup, or, in a dense table, by its
                    // run (a row of cells, then).
                    const std::uint64_t own_key = in_cell_order ? grid.key(c) : 0;
                    const std::uint32_t first = in_cell_order ? static_cast<std::uint32_t>(a) : 0;
                    const int w_lo = std::max(0, c[fast] - 1),
                              w_hi = std::min(size[fast] - 1, c[fast] + 1);
                    std::array<int, 3> nc = c;
                    for (nc[slow] = c[slow] - 1; nc[slow] <= c[slow] + 1; ++nc[slow])
                        for (nc[mid] = c[mid] - 1; nc[mid] <= c[mid] + 1; ++nc[mid])
                            if (nc[slow] >= 0 && nc[mid] >= 0 && nc[slow] < size[slow] &&
                                nc[mid] < size[mid])
                                add_row(around, nc, w_lo, w_hi, first, own_key);
                }
                found =
                    margins ? list_narrow(a, std::true_type{}) : list_narrow(a, std::false_type{});
            }
            std::sort(mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(found));
            count[a] = static_cast<std::uint32_t>(found);
            out.insert(out.end(), mine.begin(), mine.begin() + static_cast<std::ptrdiff_t>(found));
        }
        part_j[chunk] = std::move(out);
        part_extra[chunk] = std::move(extra);
    });
    row.assign(n + 1, 0);
    for (std::size_t a = 0; a < n; ++a) row[a + 1] = row[a] + count[a];
    if (part_j.size() == 1) {
        j.swap(part_j[0]);  // one thread: no second copy of the list
    } else {
        // Each chunk's pairs to their place, the first of its first row.
        j.resize(row[n]);
        for_each_chunk(n, threads, chunks, [&](Range r, std::size_t chunk) {
            auto& part = part_j[chunk];
            std::copy(part.begin(), part.end(), j.begin() + row[r.begin]);
            std::vector<std::uint32_t>().swap(part);
        });
    }
    std::vector<Pair> extra;
    for (auto& part : part_extra) extra.insert(extra.end(), part.begin(), part.end());
    if (!extra.empty()) add_to_rows(std::move(extra));
    index_pairs(threads);
}

}  // namespace sinterdem
