#include "core/cell_grid.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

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

}  // namespace sinterdem
