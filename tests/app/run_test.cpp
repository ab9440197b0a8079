// End to end: the sinterdem binary on a scaled-down pour, its exit codes, and
// that a second run does not overwrite the first without --force.
#include <gtest/gtest.h>

#include "../read_file.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

int run(const std::string& args, const fs::path& log) {
    const std::string cmd =
        std::string(SINTERDEM_BINARY) + " " + args + " > " + log.string() + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

const std::string small_pour = "run " + std::string(SINTERDEM_SOURCE_DIR) +
                               "/cases/pour/pour.toml --quiet --set insertions[0].count=200 "
                               "--set run.duration=\"0.05 s\" --set output.vtk_every=\"0.025 s\"";

}  // namespace

TEST(sinterdem_run, small_pour_writes_its_outputs) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_run_test";
    fs::remove_all(dir);
    ASSERT_EQ(run(small_pour + " --out " + (dir / "out").string(), dir.string() + ".log"), 0)
        << read_file(dir.string() + ".log");
    for (const char* f :
         {"case.resolved.toml", "stats.csv", "particles.pvd", "particles_0.vtp", "particles_1.vtp"})
        EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
    const std::string stats = read_file(dir / "out" / "stats.csv");
    EXPECT_NE(stats.find(",200,200,"), std::string::npos) << stats;  // all inserted

    // The resolved case, given back, reproduces the run bit for bit.
    ASSERT_EQ(run("run " + (dir / "out" / "case.resolved.toml").string() + " --quiet --out " +
                      (dir / "again").string(),
                  dir.string() + ".log"),
              0)
        << read_file(dir.string() + ".log");
    EXPECT_EQ(read_file(dir / "out" / "particles_1.vtp"),
              read_file(dir / "again" / "particles_1.vtp"));

    // A second run into the same folder is refused and leaves it intact.
    const std::string before = read_file(dir / "out" / "stats.csv");
    EXPECT_EQ(run(small_pour + " --out " + (dir / "out").string(), dir.string() + ".log"), 2);
    EXPECT_NE(read_file(dir.string() + ".log").find("--force"), std::string::npos);
    EXPECT_EQ(read_file(dir / "out" / "stats.csv"), before);
    fs::remove_all(dir);
}

TEST(sinterdem_run, probes_account_for_every_particle_that_fell) {
    // 200 spheres born above z = 150 mm all end in the bed below 100 mm: the
    // flow through the plane z = 100 mm (downward) adds up to the mass inserted.
    const fs::path dir = fs::temp_directory_path() / "sinterdem_probe_test";
    fs::remove_all(dir);
    ASSERT_EQ(run("run " + std::string(SINTERDEM_SOURCE_DIR) +
                      "/cases/pour/pour.toml --quiet --set insertions[0].count=200 --set "
                      "run.duration=\"0.4 s\" "
                      "--set 'probes[1].max=[\"100 mm\", \"100 mm\", \"90 mm\"]' --out " +
                      dir.string(),
                  dir.string() + ".log"),
              0)
        << read_file(dir.string() + ".log");
    std::istringstream flow(read_file(dir / "probe_feed.csv"));
    std::string line;
    std::getline(flow, line);
    EXPECT_EQ(line, "time_s,mass_crossed_kg,mass_flow_kg_s");
    double crossed = 0;
    while (std::getline(flow, line)) crossed += std::stod(line.substr(line.find(',') + 1));
    std::istringstream region(read_file(dir / "probe_lower_half.csv"));
    std::string header, last;
    std::getline(region, header);
    EXPECT_EQ(header, "time_s,count,mass_kg,top_m");
    while (std::getline(region, line)) last = line;
    // The third column, mass_kg.
    const auto second_comma = last.find(',', last.find(',') + 1);
    const double in_bed = std::stod(last.substr(second_comma + 1));
    // Mass of 200 spheres of 6 and 8 mm: compare with the bed's own count.
    EXPECT_GT(in_bed, 0.05);
    EXPECT_NEAR(crossed, in_bed,
                1e-9 + 1e-9 * in_bed);  // the region, widened to 90 mm, holds them all
    fs::remove_all(dir);
}

TEST(sinterdem_run, unwritable_output_folder_is_an_error) {
    const fs::path log = fs::temp_directory_path() / "sinterdem_unwritable.log";
    // /proc is never writable, whoever runs the test (root included).
    EXPECT_EQ(run(small_pour + " --out /proc/sinterdem_out", log), 2);
    const std::string m = read_file(log);
    EXPECT_NE(m.find("/proc/sinterdem_out"), std::string::npos) << m;
}

TEST(sinterdem_run, bad_input_exits_2_with_one_line) {
    const fs::path log = fs::temp_directory_path() / "sinterdem_bad.log";
    EXPECT_EQ(run("run /nonexistent/case.toml", log), 2);
    const std::string m = read_file(log);
    EXPECT_NE(m.find("/nonexistent/case.toml"), std::string::npos) << m;
    EXPECT_EQ(std::count(m.begin(), m.end(), '\n'), 1) << m;
    EXPECT_EQ(run(small_pour + " --set run.dt=\"1 s\" --out /tmp/sinterdem_never", log), 2);
    EXPECT_NE(read_file(log).find("run.dt"), std::string::npos);
    EXPECT_FALSE(fs::exists("/tmp/sinterdem_never"));
}
