// The scaled-down charging case (cases/charging/charging_small.toml), run with
// and without its bar: the whole chain works (feed down the chute, the bed
// builds, the pallet starts on the bed-height event and carries the bed out
// through the sink), and the bar raises the sub-cell porosity of its own cells.
//
// The bar is a 60 x 20 mm plate: the feed cannot fill the space right under it,
// so its cells (row j = 2 of slice k = 1, beside and under the plate, the
// plate's own volume excluded) hold a void that the bed without the bar does
// not have. Measured (2-core machine): 0.72-0.78 with the bar against 0.43-0.50
// without; the test asks for a gain of at least 0.1, well inside that gap and
// far above the 0.01 that sub-cell sampling allows (tests/analysis/porosity_test.cpp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>

#include "../csv.hpp"
#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::last_line;
using sinterdem::testing::read_file;
using sinterdem::testing::rows;
using sinterdem::testing::split;

namespace {

fs::path run_small(const std::string& name, const std::string& sets) {
    const fs::path dir = fs::temp_directory_path() / ("sinterdem_charging_" + name);
    fs::remove_all(dir);
    // The outflow is counted at 350 mm (the case's plane is at 450 mm, which
    // the toe of the bed reaches only at the end of its 4 s: see the test).
    const std::string cmd = std::string(SINTERDEM_BINARY) + " run " + SINTERDEM_SOURCE_DIR +
                            "/cases/charging/charging_small.toml --quiet "
                            "--set 'probes.1.point=[\"350 mm\", 0, 0]' " +
                            sets + " --out " + dir.string() + " > " + dir.string() + ".log 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << read_file(dir.string() + ".log");
    return dir;
}

// Porosity of cells (i, j, k) at the last sample of probe_porosity.csv.
std::map<std::array<int, 3>, double> last_porosity(const fs::path& dir) {
    const auto all = rows(read_file(dir / "probe_porosity.csv"));
    std::map<std::array<int, 3>, double> out;
    if (all.empty()) return out;
    const std::string last = all.back()[0];
    for (const auto& r : all)
        if (r[0] == last)
            out[{std::stoi(r[1]), std::stoi(r[2]), std::stoi(r[3])}] = std::stod(r[7]);
    return out;
}

double mean_of_bar_cells(const std::map<std::array<int, 3>, double>& p) {
    double s = 0;
    for (int i = 2; i <= 4; ++i) s += p.at({i, 2, 1});  // x from -30 to 150 mm, under the plate
    return s / 3;
}

}  // namespace

TEST(charging_case, bed_is_carried_out_and_the_bar_raises_porosity_in_its_cells) {
    const fs::path bar = run_small("bar", "");
    const fs::path plain =
        run_small("nobar", "--set walls.5.enabled=false --set probes.0.solids=[]");

    for (const auto& dir : {bar, plain}) {
        // The pallet started and carried bed through the plane at 350 mm.
        // Measured (2026-12-24, seeds 1-3, two builds that differ in rounding
        // only): 0.16 to 0.43 kg crossed by 4 s, with the bar or without; a
        // pallet that stands still lets 0.02 to 0.04 kg roll over it while
        // the bed is fed. (At the case's 450 mm, only the bed's toe arrives
        // in 4 s: 0 to 0.054 kg, a few spheres.)
        const auto out = split(last_line(read_file(dir / "probe_out.csv")));
        ASSERT_EQ(out.size(), 3u) << dir;
        EXPECT_GT(std::stod(out[1]), 0.1) << dir << ": no bed carried out (kg crossed)";
    }
    const auto with = last_porosity(bar), without = last_porosity(plain);
    ASSERT_EQ(with.size(), 8u * 4u * 3u);
    ASSERT_EQ(without.size(), with.size());
    // Without the bar these cells are inside the bed (not its free surface).
    for (int i = 2; i <= 4; ++i) EXPECT_LT(without.at({i, 2, 1}), 0.55) << i;
    EXPECT_GT(mean_of_bar_cells(with), mean_of_bar_cells(without) + 0.1);
    // Away from the bar (the bottom row) the two beds agree within their scatter.
    double d = 0;
    for (int i = 2; i <= 4; ++i) d += (with.at({i, 0, 1}) - without.at({i, 0, 1})) / 3;
    EXPECT_LT(std::abs(d), 0.05);
    fs::remove_all(bar);
    fs::remove_all(plain);
}
