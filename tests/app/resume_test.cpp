// A run killed with SIGKILL at random moments (during stepping or while a
// checkpoint is being written) and resumed each time with --resume reaches the
// same final state as the run that was never stopped, bit for bit (same thread
// count). A checkpoint from another case is refused.
#include <gtest/gtest.h>

#include "../read_file.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

// 3 s of simulated time, about 12 s of running on this project's machine: the
// 24 tries below sleep at most 12 s in all, so they land before the run ends
// (with 1 s, about 3.5 s of running, a fast host finished the run after 11 to
// 15 kills and the test failed).
const std::string args = std::string(SINTERDEM_SOURCE_DIR) +
                         "/cases/pour/pour.toml --quiet --set insertions[0].count=600 "
                         "--set run.duration=\"3 s\" --set output.checkpoint_every=\"0.01 s\" "
                         "--set output.vtk_every=\"1 s\"";

}  // namespace

TEST(resume, killed_runs_resume_to_the_same_final_state_bitwise) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_resume_test";
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string bin = SINTERDEM_BINARY;
    ASSERT_EQ(
        std::system(
            (bin + " run " + args + " --out " + (dir / "whole").string() + " > /dev/null").c_str()),
        0);

    // Kill, resume, kill again, then resume to the end.
    const std::string script = R"(
set -u
out=")" + (dir / "killed").string() +
                               R"("
kills=0
# 24 tries at a random moment each (a kill may land while a checkpoint is
# written: write, fsync, rename), then one run to the end. A kill counts only
# when the run died of it (exit status 137), not when it had finished.
for attempt in $(seq 1 24); do
  if [ -f "$out/checkpoint.bin" ]; then mode="--resume"; else mode="--force"; fi
  )" + bin + " run " + args + R"( --out "$out" $mode > "$out.log" 2>&1 &
  pid=$!
  sleep 0.$(( (RANDOM % 5) + 1 ))
  kill -9 $pid 2>/dev/null
  wait $pid 2>/dev/null
  if [ $? -eq 137 ]; then kills=$((kills + 1)); fi
done
if [ -f "$out/checkpoint.bin" ]; then mode="--resume"; else mode="--force"; fi
)" + bin + " run " + args + R"( --out "$out" $mode > "$out.log" 2>&1 || { cat "$out.log"; exit 1; }
echo "$kills" > "$out.kills"
exit 0
)";
    std::ofstream(dir / "kill.sh") << script;
    ASSERT_EQ(std::system(("bash " + (dir / "kill.sh").string()).c_str()), 0)
        << read_file(dir / "killed.log");
    const int kills = std::stoi(read_file(dir / "killed.kills"));
    EXPECT_GE(kills, 20);  // the issue asks for at least 20 kills
    std::printf("killed %d times\n", kills);
    const std::string whole = read_file(dir / "whole" / "particles_0.vtp");
    ASSERT_GT(whole.size(), 10000u);
    EXPECT_EQ(whole, read_file(dir / "killed" / "particles_0.vtp"));  // at 1 s
    // The final state, at 3 s.
    const std::string whole_end = read_file(dir / "whole" / "particles.csv");
    ASSERT_GT(whole_end.size(), 10000u);
    EXPECT_EQ(whole_end, read_file(dir / "killed" / "particles.csv"));
    fs::remove_all(dir);
}

TEST(resume, checkpoint_from_another_case_is_refused) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_resume_other";
    fs::remove_all(dir);
    const std::string bin = SINTERDEM_BINARY;
    const std::string small =
        std::string(SINTERDEM_SOURCE_DIR) +
        "/cases/pour/pour.toml --quiet --set insertions[0].count=100 "
        "--set run.duration=\"0.02 s\" --set output.checkpoint_every=\"0.005 s\"";
    ASSERT_EQ(
        std::system((bin + " run " + small + " --out " + dir.string() + " > /dev/null").c_str()),
        0);
    const std::string before = read_file(dir / "stats.csv");
    const int rc = std::system((bin + " run " + small +
                                " --set contact.adhesion.force=\"3 mN\" --resume --out " +
                                dir.string() + " > " + dir.string() + ".log 2>&1")
                                   .c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2);
    EXPECT_NE(read_file(dir.string() + ".log").find("another case"), std::string::npos)
        << read_file(dir.string() + ".log");
    EXPECT_EQ(read_file(dir / "stats.csv"), before);  // nothing written over
    fs::remove_all(dir);
}

TEST(resume, a_longer_duration_extends_a_finished_run) {
    // run.duration and [output] are not part of what a checkpoint must match:
    // the same case resumed with a longer duration goes on from its last
    // checkpoint to the new end.
    const fs::path dir = fs::temp_directory_path() / "sinterdem_resume_extend";
    fs::remove_all(dir);
    const std::string bin = SINTERDEM_BINARY;
    const std::string small = std::string(SINTERDEM_SOURCE_DIR) +
                              "/cases/pour/pour.toml --quiet --set insertions[0].count=100 "
                              "--set output.checkpoint_every=\"0.005 s\"";
    ASSERT_EQ(std::system((bin + " run " + small + " --set run.duration=\"0.02 s\" --out " +
                           dir.string() + " > /dev/null")
                              .c_str()),
              0);
    const int rc =
        std::system((bin + " run " + small + " --set run.duration=\"0.03 s\" --resume --out " +
                     dir.string() + " > " + dir.string() + ".log 2>&1")
                        .c_str());
    ASSERT_EQ(WEXITSTATUS(rc), 0) << read_file(dir.string() + ".log");
    const std::string stats = read_file(dir / "stats.csv");
    const auto last = stats.substr(stats.rfind('\n', stats.size() - 2) + 1);
    EXPECT_NEAR(std::stod(last), 0.03, 1e-4) << last;
    fs::remove_all(dir);
}
