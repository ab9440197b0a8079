// A scaled-down angle-of-repose case (0.3 kg instead of 4 kg, the gate opened
// earlier): the whole chain runs (fill, gate, discharge, heap on the pipe,
// spill over the rim), a heap is measured at the end, and no mass is lost:
// every inserted sphere is still in the domain or counted out by it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "../csv.hpp"
#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

using sinterdem::testing::last_line;
using sinterdem::testing::split;

TEST(aor_case, scaled_down_heap_forms_on_the_pipe_and_no_mass_is_lost) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_aor_small";
    fs::remove_all(dir);
    const std::string cmd =
        std::string(SINTERDEM_BINARY) + " run " + SINTERDEM_SOURCE_DIR +
        "/cases/aor/aor_8mm.toml --quiet --set insertions[0].mass=\"0.3 kg\" "
        "--set walls[2].motion.start=\"0.2 s\" --set walls[2].motion.stop=\"0.5 s\" "
        "--set run.duration=\"1.4 s\" --set output.vtk_every=\"1.4 s\" --out " +
        dir.string() + " > " + dir.string() + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << read_file(dir.string() + ".log");

    // probe_aor.csv: time, angle, spread, four sides, heap particles.
    const auto aor = split(last_line(read_file(dir / "probe_aor.csv")));
    ASSERT_EQ(aor.size(), 8u);
    const double angle = std::stod(aor[1]);
    const int heap = std::stoi(aor[7]);
    EXPECT_GE(heap, 20) << "no heap on the pipe";
    EXPECT_TRUE(std::isfinite(angle));
    EXPECT_GT(angle, 5.0);  // a heap, not a flat layer
    EXPECT_LT(angle, 60.0);

    // stats.csv: time, particles, inserted, mass_out_kg, ...
    const auto stats = split(last_line(read_file(dir / "stats.csv")));
    const double particles = std::stod(stats[1]), inserted = std::stod(stats[2]),
                 out = std::stod(stats[3]);
    const double sphere = 2500 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.004, 3);
    EXPECT_GE(inserted * sphere, 0.3);
    EXPECT_NEAR(particles + out / sphere, inserted, 1e-6);
    fs::remove_all(dir);
}
