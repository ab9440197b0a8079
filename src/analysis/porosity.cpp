#include "analysis/porosity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sinterdem {

double CellCount::porosity() const {
    const auto counted = total - excluded;
    if (counted == 0) return std::numeric_limits<double>::quiet_NaN();
    return static_cast<double>(counted - solid) / static_cast<double>(counted);
}

namespace {

// The sub-cells of the whole grid, one flag each (x fastest).
struct SubcellFlags {
    std::array<int, 3> n{};
    std::vector<std::uint8_t> flag;  // 0 void, 1 particle, 2 equipment
    std::size_t index(int a, int b, int c) const {
        return (static_cast<std::size_t>(c) * static_cast<std::size_t>(n[1]) +
                static_cast<std::size_t>(b)) *
                   static_cast<std::size_t>(n[0]) +
               static_cast<std::size_t>(a);
    }
};

// Sub-cell index range [first, last] whose centres may lie within [lo, hi].
void index_range(const SubcellGrid& g, const SubcellFlags& f, const Vec3& lo, const Vec3& hi,
                 std::array<int, 3>& first, std::array<int, 3>& last) {
    const double s = g.subcell();
    for (int d = 0; d < 3; ++d) {
        first[d] = std::max(0, static_cast<int>(std::ceil((lo[d] - g.origin[d]) / s - 0.5)));
        last[d] =
            std::min(f.n[d] - 1, static_cast<int>(std::floor((hi[d] - g.origin[d]) / s - 0.5)));
    }
}

void mark_equipment(const SubcellGrid& g, SubcellFlags& f, const SolidTest& equipment,
                    const Vec3& lo, const Vec3& hi) {
    std::array<int, 3> a{}, b{};
    index_range(g, f, lo, hi, a, b);
    const double s = g.subcell();
    for (int k = a[2]; k <= b[2]; ++k)
        for (int j = a[1]; j <= b[1]; ++j)
            for (int i = a[0]; i <= b[0]; ++i)
                if (equipment(g.origin + s * Vec3(i + 0.5, j + 0.5, k + 0.5)))
                    f.flag[f.index(i, j, k)] = 2;
}

void mark_particles(const Particles& p, const SubcellGrid& g, SubcellFlags& f) {
    const double s = g.subcell();
    for (std::size_t q = 0; q < p.size(); ++q) {
        const Vec3& c = p.x[q];
        const double r = p.radius[q];
        std::array<int, 3> a{}, b{};
        index_range(g, f, c.array() - r, c.array() + r, a, b);
        for (int k = a[2]; k <= b[2]; ++k)
            for (int j = a[1]; j <= b[1]; ++j)
                for (int i = a[0]; i <= b[0]; ++i) {
                    auto& flag = f.flag[f.index(i, j, k)];
                    if (flag == 0 &&
                        (g.origin + s * Vec3(i + 0.5, j + 0.5, k + 0.5) - c).squaredNorm() <= r * r)
                        flag = 1;
                }
    }
}

}  // namespace

std::vector<CellCount> subcell_porosity(const Particles& p, const SubcellGrid& g,
                                        const SolidTest& equipment, const Vec3& equipment_lo,
                                        const Vec3& equipment_hi) {
    SubcellFlags f;
    for (int d = 0; d < 3; ++d) f.n[d] = g.cells[d] * g.subcells_per_cell;
    f.flag.assign(static_cast<std::size_t>(f.n[0]) * static_cast<std::size_t>(f.n[1]) *
                      static_cast<std::size_t>(f.n[2]),
                  0);
    if (equipment) mark_equipment(g, f, equipment, equipment_lo, equipment_hi);
    mark_particles(p, g, f);

    std::vector<CellCount> out(g.cell_count());
    const int m = g.subcells_per_cell;
    for (int k = 0; k < f.n[2]; ++k)
        for (int j = 0; j < f.n[1]; ++j)
            for (int i = 0; i < f.n[0]; ++i) {
                auto& cell = out[g.cell_index(i / m, j / m, k / m)];
                ++cell.total;
                const auto flag = f.flag[f.index(i, j, k)];
                if (flag == 1) ++cell.solid;
                if (flag == 2) ++cell.excluded;
            }
    return out;
}

}  // namespace sinterdem
