// What a run writes, and when, leaves its particles' bits alone: the same case
// with other checkpoint, frame and stats intervals, or a longer duration (whose
// default checkpoint interval is another), reaches the same state at a common
// time, bit for bit; and a run extended from its last checkpoint ends where the
// longer run ends. With margins by speed (the checkpoint keeps the margins its
// lists were built with). Each check fails when a checkpoint is written at a
// step that did not rebuild the lists, or forces a rebuild of its own.
#include <gtest/gtest.h>

#include "../read_file.hpp"

#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

// 600 spheres poured into the box, falling and landing at 0.2 s (so that
// their margins differ): a rebuild every few steps. Under a second per run.
const std::string base = std::string(SINTERDEM_SOURCE_DIR) +
                         "/cases/pour/pour.toml --quiet --set insertions[0].count=600 "
                         "--set run.threads=1 --set run.skin_lookahead=\"10 ms\" "
                         // a step that divides every interval below
                         "--set run.dt=\"1e-5 s\"";

int run(const fs::path& out, const std::string& settings, const char* mode = "--force") {
    const std::string cmd = std::string(SINTERDEM_BINARY) + " run " + base + " " + settings +
                            " --out " + out.string() + " " + mode + " > " + out.string() +
                            ".log 2>&1";
    return std::system(cmd.c_str());
}

}  // namespace

TEST(output_intervals, leave_the_particles_bits_alone) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_output_intervals";
    fs::remove_all(dir);
    fs::create_directories(dir);
    // a: frames at 0.1 and 0.2 s, a checkpoint every 0.01 s.
    ASSERT_EQ(run(dir / "a",
                  "--set run.duration=\"0.2 s\" --set output.checkpoint_every=\"0.01 s\" "
                  "--set output.vtk_every=\"0.1 s\""),
              0)
        << read_file(dir / "a.log");
    // b: other intervals for everything written (the default checkpoint interval).
    ASSERT_EQ(run(dir / "b",
                  "--set run.duration=\"0.2 s\" --set output.vtk_every=\"0.1 s\" "
                  "--set output.stats_every=\"0.003 s\""),
              0)
        << read_file(dir / "b.log");
    // c: longer, with its own default checkpoint interval (0.03 s).
    ASSERT_EQ(run(dir / "c", "--set run.duration=\"0.3 s\" --set output.vtk_every=\"0.1 s\""), 0)
        << read_file(dir / "c.log");
    const std::string a_end = read_file(dir / "a" / "particles.csv");
    ASSERT_GT(a_end.size(), 10000u);
    EXPECT_TRUE(a_end == read_file(dir / "b" / "particles.csv"));
    // The frame at 0.2 s: a's last, c's second.
    const std::string a_frame = read_file(dir / "a" / "particles_1.vtp");
    ASSERT_GT(a_frame.size(), 10000u);
    EXPECT_TRUE(a_frame == read_file(dir / "c" / "particles_1.vtp"));
    // a extended to 0.3 s from its last checkpoint (the spheres still landing)
    // ends where c ends.
    ASSERT_EQ(
        run(dir / "a", "--set run.duration=\"0.3 s\" --set output.vtk_every=\"0.1 s\"", "--resume"),
        0)
        << read_file(dir / "a.log");
    const std::string c_end = read_file(dir / "c" / "particles.csv");
    ASSERT_GT(c_end.size(), 10000u);
    EXPECT_TRUE(c_end == read_file(dir / "a" / "particles.csv"));
    fs::remove_all(dir);
}
