// sinterdem and LIGGGHTS 3.8.0 on the same bed with the same law: the
// settled bed of shared/bench/liggghts_settled_bed restarted at rest, without
// rolling friction (the one term whose models differ: see
// tools/results/settled_bed.md), through `bench_settled_bed --physics
// --no-rolling`. It holds both codes' energies, every 100 steps, to 2% of
// their peak, and their bed's height and coordination at the end to a
// hundredth of a diameter and 1% (the bench states why). Skipped where
// liggghts or the shared folder is missing.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace fs = std::filesystem;

TEST(liggghts_physics, the_two_codes_give_the_same_energies_and_bed_without_rolling_friction) {
    const fs::path bench = fs::path(SINTERDEM_SOURCE_DIR) / "../shared/bench/liggghts_settled_bed";
    if (!fs::exists(bench / "data.bed.gz"))
        GTEST_SKIP() << "shared/bench is not beside the project";
    if (std::system("command -v liggghts > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "liggghts is not installed (tools/setup.sh installs it)";
    const std::string cmd = std::string(SINTERDEM_BENCH) + " --bench '" + bench.string() +
                            "' --physics --no-rolling --steps 500 2>&1";
    FILE* out = popen(cmd.c_str(), "r");
    ASSERT_NE(out, nullptr);
    std::string text;
    char buf[512];
    while (std::fgets(buf, sizeof buf, out)) text += buf;
    const int status = pclose(out);
    EXPECT_EQ(status, 0) << text;
    EXPECT_NE(text.find("the same physics within the tolerances: yes"), std::string::npos) << text;
    // Every sample was compared: 600 steps, 7 rows of energies.
    EXPECT_NE(text.find("\n   600 "), std::string::npos) << text;
}
