// The sub-cell porosity against packings of known porosity.
// - A simple cubic lattice of touching spheres has porosity 1 - pi/6 = 0.4764.
//   The sub-cell method samples each sphere at the sub-cell centres; for a
//   lattice at a random offset to the grid the count is an unbiased estimate of
//   the sphere's volume, so the mean over offsets must fall within 4 standard
//   errors of the exact value (a false alarm 1 time in 16,000), and each single
//   offset within the spread that the sub-cell size allows (checked at two sizes
//   to show that it shrinks).
// - Excluded equipment: sub-cells inside a solid box count in neither void nor
//   solid, so the porosity of the particles around it is unchanged.
#include "analysis/porosity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/random.hpp"

using namespace sinterdem;

namespace {

const double exact = 1 - std::numbers::pi / 6;

// Touching spheres of diameter d on a cubic lattice filling the box
// [0, n d]^3, shifted by `offset` (wrapped, so the box stays filled).
Particles lattice(double d, int n, const Vec3& offset) {
    Particles p;
    for (int k = -1; k <= n; ++k)
        for (int j = -1; j <= n; ++j)
            for (int i = -1; i <= n; ++i)
                p.add(offset + d * Vec3(i + 0.5, j + 0.5, k + 0.5), Vec3::Zero(), d / 2, 2500, 0);
    return p;
}

SubcellGrid grid(double cell, int per_cell, int cells) {
    SubcellGrid g;
    g.cell = cell;
    g.subcells_per_cell = per_cell;
    g.cells = {cells, cells, cells};
    return g;
}

double mean_porosity(const std::vector<CellCount>& counts) {
    double s = 0;
    for (const auto& c : counts) s += c.porosity();
    return s / static_cast<double>(counts.size());
}

}  // namespace

TEST(Porosity, SimpleCubicLatticeAtTheSeedsResolution) {
    // 60 mm cells of 2 mm sub-cells (the seed's charging case) on 15 mm spheres
    // (the seed used 16 mm): four lattice spacings per cell, so every cell holds
    // exactly the lattice's porosity whatever the offset, and what is left is
    // the sampling by sub-cells.
    const SubcellGrid g = grid(0.06, 30, 2);
    Random rnd(7);
    std::vector<double> values;
    const double d = 0.015;
    for (int trial = 0; trial < 24; ++trial) {
        const Vec3 offset = d * Vec3(rnd.uniform(0, 1), rnd.uniform(0, 1), rnd.uniform(0, 1));
        values.push_back(mean_porosity(subcell_porosity(lattice(d, 8, offset), g)));
    }
    double mean = 0, var = 0;
    for (double v : values) mean += v / static_cast<double>(values.size());
    for (double v : values) var += (v - mean) * (v - mean) / static_cast<double>(values.size() - 1);
    const double standard_error = std::sqrt(var / static_cast<double>(values.size()));
    EXPECT_NEAR(mean, exact, 4 * standard_error + 1e-4);
    // One sample at 2 mm sub-cells on 16 mm spheres: the count is off by the
    // sub-cells cut by the surfaces: up to 0.005 over these 24 offsets.
    for (double v : values) EXPECT_NEAR(v, exact, 0.008);
}

TEST(Porosity, FinerSubcellsConvergeOnTheExactValue) {
    const double d = 0.016;  // five spacings per 80 mm cell
    const Vec3 offset(0.0031, 0.0057, 0.0013);
    const double coarse = mean_porosity(subcell_porosity(lattice(d, 5, offset), grid(0.08, 10, 1)));
    const double fine = mean_porosity(subcell_porosity(lattice(d, 5, offset), grid(0.08, 160, 1)));
    EXPECT_NEAR(fine, exact, 0.002);  // 0.5 mm sub-cells on 16 mm spheres
    EXPECT_LT(std::abs(fine - exact), std::abs(coarse - exact) + 1e-3);
}

TEST(Porosity, EmptyCellIsAllVoidAndCountsEverySubcell) {
    const auto counts = subcell_porosity(Particles{}, grid(0.06, 30, 1));
    ASSERT_EQ(counts.size(), 1u);
    EXPECT_EQ(counts[0].total, 27000u);
    EXPECT_DOUBLE_EQ(counts[0].porosity(), 1.0);
}

TEST(Porosity, EquipmentVolumeIsExcluded) {
    // A solid slab fills the lower third of a cell of lattice: the porosity
    // counts only the rest, so it stays the lattice's.
    const double d = 0.016;
    const SubcellGrid g = grid(0.064, 32, 1);
    const Particles p = lattice(d, 4, Vec3::Zero());
    const Vec3 lo(-1, -1, -1), hi(1, 1, 0.016);
    auto slab = [&](const Vec3& x) { return x.z() <= hi.z(); };
    const auto with = subcell_porosity(p, g, slab, lo, hi);
    const auto without = subcell_porosity(p, g);
    EXPECT_EQ(with[0].excluded, 32u * 32u * 8u);
    EXPECT_NEAR(with[0].porosity(), without[0].porosity(), 0.005);
    // Sub-cells in the equipment are not counted as solid, even under a particle.
    EXPECT_LT(with[0].solid, without[0].solid);
    // All of a cell inside equipment has no porosity.
    auto everywhere = [](const Vec3&) { return true; };
    EXPECT_TRUE(std::isnan(subcell_porosity(p, g, everywhere, lo, Vec3(1, 1, 1))[0].porosity()));
}

TEST(Porosity, CellsAreIndexedXFastest) {
    // One sphere in cell (1, 0, 2) of a 2 x 1 x 3 grid: only that cell has solid.
    SubcellGrid g = grid(0.06, 30, 1);
    g.cells = {2, 1, 3};
    Particles p;
    p.add(g.cell_centre(1, 0, 2), Vec3::Zero(), 0.01, 2500, 0);
    const auto counts = subcell_porosity(p, g);
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 2; ++i) {
            const auto& c = counts[g.cell_index(i, 0, k)];
            if (i == 1 && k == 2) {
                // 4/3 pi (10 mm)^3 over (2 mm)^3 sub-cells: 523.6 on average.
                EXPECT_NEAR(static_cast<double>(c.solid), 523.6, 40);
            } else {
                EXPECT_EQ(c.solid, 0u);
            }
        }
}
