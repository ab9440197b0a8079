// A scaled-down angle-of-repose case (0.3 kg of 8 mm instead of 4 kg, the gate
// opened earlier), run once without adhesion and once with 15 mN: the whole
// chain runs (fill, gate, discharge, heap on the pipe, spill over the rim), a
// heap is measured at the end, no mass is lost (every inserted sphere is still
// in the domain or counted out of it), and adhesion steepens the heap.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <numbers>

#include "../csv.hpp"
#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::last_line;
using sinterdem::testing::read_file;
using sinterdem::testing::split;

namespace {

struct SmallHeap {
    double angle = NAN;
    int heap = 0;
    double particles = 0, inserted = 0, mass_out = 0;
};

// Runs the scaled-down case with the given adhesion, and reads the last rows of
// probe_aor.csv (time, angle, spread, four sides, heap particles, rim-to-top angle) and stats.csv
// (time, particles, inserted, mass_out_kg, ...).
SmallHeap run_small_heap(int adhesion_mN) {
    const fs::path dir =
        fs::temp_directory_path() / ("sinterdem_aor_small_" + std::to_string(adhesion_mN));
    fs::remove_all(dir);
    const std::string cmd =
        std::string(SINTERDEM_BINARY) + " run " + SINTERDEM_SOURCE_DIR +
        "/cases/aor/aor_8mm.toml --quiet --set insertions[0].mass=\"0.3 kg\" "
        "--set walls[2].motion.start=\"0.2 s\" --set walls[2].motion.stop=\"0.5 s\" "
        "--set run.duration=\"1.4 s\" --set output.vtk_every=\"1.4 s\" "
        "--set contact.adhesion.force=\"" +
        std::to_string(adhesion_mN) + " mN\" --out " + dir.string() + " > " + dir.string() +
        ".log 2>&1";
    SmallHeap h;
    if (std::system(cmd.c_str()) != 0) {
        ADD_FAILURE() << read_file(dir.string() + ".log");
        return h;
    }
    const auto aor = split(last_line(read_file(dir / "probe_aor.csv")));
    const auto stats = split(last_line(read_file(dir / "stats.csv")));
    EXPECT_EQ(aor.size(), 9u);
    if (aor.size() == 9u) {
        h.angle = std::stod(aor[1]);
        h.heap = std::stoi(aor[7]);
    }
    h.particles = std::stod(stats[1]);
    h.inserted = std::stod(stats[2]);
    h.mass_out = std::stod(stats[3]);
    fs::remove_all(dir);
    return h;
}

}  // namespace

// Adhesion steepens the heap, and a steeper heap on the pipe holds more spheres.
// The held count is the measure asked of one seed: its angle fit scatters too
// much. Seeds 1-4 of this scaled-down case (2026-12-24, two builds that differ
// in rounding only) held 173 to 187 spheres without adhesion and 217 to 229
// with 15 mN, at least 33 more in each seed; 20 more are asked. Their angles
// rose by 0.8 to 12.6 degrees (means 16.5 and 23.9 over the eight pairs), so
// one seed is asked only that the angle does not fall. (One test, so that the
// two runs are made once: ctest runs each test in a process of its own.)
TEST(aor_case, scaled_down_heap_forms_keeps_its_mass_and_steepens_with_adhesion) {
    const std::map<int, SmallHeap> heaps{{0, run_small_heap(0)}, {15, run_small_heap(15)}};
    const double sphere = 2500 * 4.0 / 3.0 * std::numbers::pi * std::pow(0.004, 3);
    for (const auto& [force, h] : heaps) {
        EXPECT_GE(h.heap, 20) << "no heap on the pipe at " << force << " mN";
        EXPECT_TRUE(std::isfinite(h.angle));
        EXPECT_GT(h.angle, 5.0);  // a heap, not a flat layer
        EXPECT_LT(h.angle, 60.0);
        EXPECT_GE(h.inserted * sphere, 0.3);
        EXPECT_NEAR(h.particles + h.mass_out / sphere, h.inserted, 1e-6) << force << " mN";
    }
    const SmallHeap &dry = heaps.at(0), &wet = heaps.at(15);
    EXPECT_GT(wet.heap, dry.heap + 20) << "0 mN: " << dry.heap << ", 15 mN: " << wet.heap;
    EXPECT_GT(wet.angle, dry.angle) << "0 mN: " << dry.angle << ", 15 mN: " << wet.angle;
}
