#include "core/neighbour_list.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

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
    // Keep the dense grid no larger than a few cells per particle: a particle far
    // away (flying off) must not allocate a huge empty grid.
    const double max_cells = 8.0 * static_cast<double>(x.size()) + 4096.0;
    Vec3 extent = (hi - lo).cwiseMax(Vec3::Constant(min_cell));
    while ((extent / g.cell).array().ceil().prod() > max_cells) g.cell *= 1.5;
    g.origin = lo;
    g.nx = static_cast<int>(std::ceil(extent.x() / g.cell)) + 1;
    g.ny = static_cast<int>(std::ceil(extent.y() / g.cell)) + 1;
    g.nz = static_cast<int>(std::ceil(extent.z() / g.cell)) + 1;
    return g;
}

namespace {
std::uint64_t spread_bits(std::uint64_t v) {  // 21 bits -> every third bit
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
}
}  // namespace

std::vector<std::uint32_t> morton_order(const std::vector<Vec3>& x, const CellGrid& grid) {
    std::vector<std::uint64_t> key(x.size());
    for (std::size_t k = 0; k < x.size(); ++k) {
        auto c = grid.cell_of(x[k]);
        key[k] = spread_bits(static_cast<std::uint64_t>(c[0])) |
                 spread_bits(static_cast<std::uint64_t>(c[1])) << 1 |
                 spread_bits(static_cast<std::uint64_t>(c[2])) << 2;
    }
    std::vector<std::uint32_t> order(x.size());
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return key[a] < key[b]; });
    return order;
}

void NeighbourList::build(const Particles& p, const CellGrid& grid, double skin, int threads) {
    const std::size_t n = p.size();
    // Cell heads: particles of one cell are contiguous only if sorted by cell, which
    // the Morton order is not across cell boundaries, so bin them explicitly.
    const std::size_t ncell = static_cast<std::size_t>(grid.nx) * grid.ny * grid.nz;
    std::vector<std::uint32_t> cell_start(ncell + 1, 0), in_cell(n), cell_index(n);
    for (std::size_t k = 0; k < n; ++k) {
        auto c = grid.cell_of(p.x[k]);
        cell_index[k] = static_cast<std::uint32_t>((c[2] * grid.ny + c[1]) * grid.nx + c[0]);
        ++cell_start[cell_index[k] + 1];
    }
    std::partial_sum(cell_start.begin(), cell_start.end(), cell_start.begin());
    {
        std::vector<std::uint32_t> fill(cell_start.begin(), cell_start.end() - 1);
        for (std::size_t k = 0; k < n; ++k)
            in_cell[fill[cell_index[k]]++] = static_cast<std::uint32_t>(k);
    }

    // The old list is not needed any more: freeing it first lowers the peak memory.
    for (auto* old : {&j, &i, &pair_by_j}) std::vector<std::uint32_t>().swap(*old);

    // Each thread lists the pairs of its own range of i, in index order.
    std::vector<std::vector<std::uint32_t>> part_j(static_cast<std::size_t>(threads));
    std::vector<std::uint32_t> count(n, 0);
    for_each_range(n, threads, [&](Range r, int t) {
        auto& out = part_j[static_cast<std::size_t>(t)];
        out.clear();
        std::vector<std::uint32_t> mine;
        for (std::size_t a = r.begin; a < r.end; ++a) {
            const auto c = grid.cell_of(p.x[a]);
            mine.clear();
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int cx = c[0] + dx, cy = c[1] + dy, cz = c[2] + dz;
                        if (cx < 0 || cy < 0 || cz < 0 || cx >= grid.nx || cy >= grid.ny ||
                            cz >= grid.nz)
                            continue;
                        const std::size_t cell =
                            (static_cast<std::size_t>(cz) * grid.ny + cy) * grid.nx + cx;
                        for (std::uint32_t s = cell_start[cell]; s < cell_start[cell + 1]; ++s) {
                            const std::uint32_t b = in_cell[s];
                            if (b <= a) continue;
                            const double reach = p.radius[a] + p.radius[b] + skin;
                            if ((p.x[a] - p.x[b]).squaredNorm() < reach * reach) mine.push_back(b);
                        }
                    }
            std::sort(mine.begin(), mine.end());
            count[a] = static_cast<std::uint32_t>(mine.size());
            out.insert(out.end(), mine.begin(), mine.end());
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
