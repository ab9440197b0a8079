// A run that blows up stops with the step, the particle and the contact, and a
// command that replays it from the last checkpoint with output at every step;
// the replay blows up at the same step (the run is deterministic).
//
// The blow-up: spheres of 8 mm fall 50-100 mm onto a floor whose contact is far
// too soft (3 N/m: the weight alone would press a sphere 2 mm in, and the fall
// much deeper), so a sphere sinks past run.max_overlap (50% of its radius).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "../csv.hpp"
#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::read_file;
using sinterdem::testing::rows;

namespace {

// Runs a command line through bash from a script file (no second quoting).
int shell(const std::string& cmd) {
    const fs::path script = fs::temp_directory_path() / "sinterdem_blow_up.sh";
    std::ofstream(script) << cmd << "\n";
    const int status = std::system(("bash " + script.string()).c_str());
    fs::remove(script);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string step_of(const std::string& msg) {
    return msg.substr(0, msg.find(','));
}

}  // namespace

TEST(blow_up, stops_naming_step_particle_and_contact_and_the_replay_repeats_it) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_blow_up";
    const fs::path err = dir.string() + ".err";
    fs::remove_all(dir);
    const std::string sets =
        " --set insertions.0.count=200 --set 'contact.voigt_normal.stiffness=\"3 N/m\"'"
        " --set 'contact.tangential_spring.stiffness=\"0.01 N/m\"' --set 'run.duration=\"1 s\"'";
    const int rc = shell(std::string(SINTERDEM_BINARY) + " run " + SINTERDEM_SOURCE_DIR +
                         "/tests/bad_inputs/base.toml --quiet --out " + dir.string() + sets +
                         " > /dev/null 2> " + err.string());
    const std::string msg = read_file(err);
    EXPECT_EQ(rc, 3) << msg;
    EXPECT_TRUE(msg.starts_with("sinterdem: step ")) << msg;
    EXPECT_NE(msg.find("particle id "), std::string::npos) << msg;
    EXPECT_NE(msg.find("overlaps wall floor"), std::string::npos) << msg;
    EXPECT_NE(msg.find("run.max_overlap"), std::string::npos) << msg;
    const std::string marker = "output at every step: ";
    const auto at = msg.find(marker);
    ASSERT_NE(at, std::string::npos) << msg;
    std::string replay = msg.substr(at + marker.size());
    replay = replay.substr(0, replay.find_last_not_of('\n') + 1);
    ASSERT_TRUE(replay.starts_with("sinterdem run ")) << replay;
    EXPECT_NE(replay.find("--resume"), std::string::npos) << replay;

    // The replay: the binary for "sinterdem", the rest as printed.
    const std::string cmd =
        std::string(SINTERDEM_BINARY) + replay.substr(std::string("sinterdem").size());
    const fs::path err2 = dir.string() + ".err2";
    const int rc2 = shell(cmd + " --quiet > /dev/null 2> " + err2.string());
    const std::string msg2 = read_file(err2);
    EXPECT_EQ(rc2, 3) << msg2;
    EXPECT_EQ(step_of(msg2), step_of(msg)) << msg2;
    // Output at every step since the checkpoint: the last rows are one step
    // apart (dt = 0.66 ms here; the run's own interval is 1 ms).
    const auto stats = rows(read_file(dir / "stats.csv"));
    ASSERT_GE(stats.size(), 3u);
    const double dt = std::stod(stats[stats.size() - 1][0]) - std::stod(stats[stats.size() - 2][0]);
    EXPECT_LT(dt, 0.0007);
    EXPECT_NEAR(std::stod(stats[stats.size() - 2][0]) - std::stod(stats[stats.size() - 3][0]), dt,
                1e-5);  // stats.csv prints 6 digits
    fs::remove_all(dir);
    fs::remove(err);
    fs::remove(err2);
}
