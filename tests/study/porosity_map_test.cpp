// The porosity map as the probe writes it, and the cells around a bar.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "study/porosity_map.hpp"

using namespace sinterdem;
namespace fs = std::filesystem;

namespace {

// A 4 x 5 x 3 grid of 60 mm cells from (-0.15, 0.01, 0), two samples; the last
// one's porosity encodes the cell: 0.1 i + 0.01 j + 0.001 k.
std::string write_map() {
    const std::string path = (fs::temp_directory_path() / "sinterdem_map_test.csv").string();
    std::ofstream out(path);
    out << "time_s,i,j,k,x_m,y_m,z_m,porosity,solid_subcells,excluded_subcells,subcells\n";
    for (double t : {2.0, 4.0})
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 5; ++j)
                for (int i = 0; i < 4; ++i)
                    out << t << "," << i << "," << j << "," << k << "," << -0.15 + 0.06 * (i + 0.5)
                        << "," << 0.01 + 0.06 * (j + 0.5) << "," << 0.06 * (k + 0.5) << ","
                        << (t == 4.0 ? 0.1 * i + 0.01 * j + 0.001 * k : 0.5) << ",0,0,27000\n";
    return path;
}

bool has(const std::vector<CellIndex>& v, int i, int j, int k) {
    return std::find(v.begin(), v.end(), CellIndex{i, j, k}) != v.end();
}

}  // namespace

TEST(porosity_map, reads_the_last_sample_and_the_grid) {
    const PorosityMap m = read_porosity_map(write_map());
    EXPECT_EQ(m.time, 4.0);
    EXPECT_NEAR(m.cell, 0.06, 1e-12);
    EXPECT_NEAR((m.origin - Vec3(-0.15, 0.01, 0)).norm(), 0, 1e-12);
    EXPECT_EQ(m.cells, (std::array<int, 3>{4, 5, 3}));
    EXPECT_NEAR(m.porosity.at({2, 3, 1}), 0.231, 1e-12);
}

TEST(porosity_map, regions_around_a_bar_along_x) {
    const PorosityMap m = read_porosity_map(write_map());
    // A 60 x 20 mm bar at y = 150-170 (row 2), z = 60-120 (slice 1), x from -150
    // to 30 mm: cells i = 0, 1, 2 have their centres within its length.
    const std::vector<std::array<Vec3, 2>> bar = {
        {Vec3(-0.15, 0.15, 0.06), Vec3(0.03, 0.17, 0.12)}};
    const BarRegions r = bar_regions(m, bar, 0, 1);
    EXPECT_EQ(r.bar.size(), 3u);
    for (int i = 0; i < 3; ++i) {
        EXPECT_TRUE(has(r.bar, i, 2, 1));
        EXPECT_TRUE(has(r.below, i, 1, 1));
        EXPECT_TRUE(has(r.above, i, 3, 1));
        EXPECT_TRUE(has(r.beside, i, 2, 0));
        EXPECT_TRUE(has(r.beside, i, 2, 2));
    }
    EXPECT_EQ(r.below.size(), 3u);
    EXPECT_EQ(r.beside.size(), 6u);
    EXPECT_EQ(r.length.size(), 3u * 5 * 3);
    EXPECT_FALSE(has(r.bar, 3, 2, 1));  // beyond the bar's end
}

TEST(porosity_map, a_bar_across_two_rows_has_its_neighbours_outside_both) {
    const PorosityMap m = read_porosity_map(write_map());
    // 60 mm high from y = 100 to 160: rows 1 and 2.
    const std::vector<std::array<Vec3, 2>> bar = {
        {Vec3(-0.15, 0.10, 0.07), Vec3(0.21, 0.16, 0.09)}};
    const BarRegions r = bar_regions(m, bar, 0, 1);
    EXPECT_TRUE(has(r.bar, 0, 1, 1) && has(r.bar, 0, 2, 1));
    EXPECT_TRUE(has(r.below, 0, 0, 1));
    EXPECT_TRUE(has(r.above, 0, 3, 1));
    EXPECT_EQ(r.beside.size(), 4u * 2 * 2);
}

TEST(porosity_map, a_file_that_is_not_a_map_is_refused) {
    const std::string path = (fs::temp_directory_path() / "sinterdem_not_a_map.csv").string();
    std::ofstream(path) << "time_s,mass\n0,1\n";
    EXPECT_THROW(read_porosity_map(path), InputError);
}
