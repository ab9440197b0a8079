// The workflow on another code's data, scaled down (cases/crosscode/): LIGGGHTS
// 3.8 makes measurements of a reference material and of two variants on the
// plate apparatus (600 spheres in place of 2000, two drop heights, two seeds),
// and sinterdem's diagnose, run against the reference, must
//  - name the plate's friction for the variant whose plate is slippery (the
//    one candidate that lowers what stays on the plate), and
//  - say nothing is new for a repeat of the reference on other seeds.
// Skipped where liggghts is not installed (tools/setup.sh installs it).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "../read_file.hpp"
#include "../test_folder.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

int shell(const std::string& cmd) {
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void write_study(const fs::path& dir, const std::string& measurements, const std::string& out) {
    const std::string src = SINTERDEM_SOURCE_DIR;
    std::ofstream(dir / (out + ".toml"))
        << "case = \"" << src << "/cases/crosscode/plate.toml\"\n"
        << "measurements = \"" << measurements << "\"\nagainst = \"reference.csv\"\n"
        << "out = \"" << out << "\"\nseeds = [1, 2]\njobs = 2\n"
        << "set = [\"insertions.0.count=600\"]\nslope_condition = \"drop_mm\"\n"
        << "[conditions.drop_mm]\nkeys = [\"insertions.0.region.base.2\"]\nunit = \"mm\"\n"
        << "[observables.mass_g]\nprobe = \"plate\"\ncolumn = \"mass_kg\"\nscale = 1000\n"
        << "[observables.top_mm]\nprobe = \"plate\"\ncolumn = \"top_m\"\nscale = 1000\n"
        << "[[candidates]]\nname = \"adhesion\"\nkey = \"contact.adhesion.force\"\n"
        << "unit = \"mN\"\nstrengths = [0.5]\n"
        << "[[candidates]]\nname = \"plate_friction\"\n"
        << "key = \"walls.0.contact.tangential_spring.friction\"\nstrengths = [0.3]\n"
        << "[[candidates]]\nname = \"rolling_everywhere\"\n"
        << "keys = [\"contact.rolling_friction.coefficient\", "
        << "\"walls.0.contact.rolling_friction.coefficient\"]\nstrengths = [0.3]\n";
}

}  // namespace

TEST(crosscode, liggghts_data_with_a_slippery_plate_name_it_and_a_repeat_says_nothing_new) {
    if (shell("command -v liggghts > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "liggghts is not installed (tools/setup.sh installs it)";
    const fs::path dir = sinterdem::testing::test_folder("sinterdem_crosscode");
    const std::string make = "/usr/bin/python3 " + std::string(SINTERDEM_SOURCE_DIR) +
                             "/cases/crosscode/make_measurements.py --seeds 2 --count 600 "
                             "--drops 60 200 --variants reference slippery_plate "
                             "reference_repeat --out " +
                             dir.string() + " > " + (dir / "make.log").string() + " 2>&1";
    ASSERT_EQ(shell(make), 0) << read_file(dir / "make.log");
    for (const char* v : {"slippery_plate", "reference_repeat"}) {
        write_study(dir, std::string(v) + ".csv", std::string("out_") + v);
        const std::string cmd = "cd " + dir.string() + " && " + SINTERDEM_BINARY +
                                " diagnose out_" + v + ".toml > " + v + ".log 2>&1";
        ASSERT_EQ(shell(cmd), 0) << read_file(dir / (std::string(v) + ".log"));
    }
    const std::string slippery = read_file(dir / "out_slippery_plate/diagnose.txt");
    EXPECT_NE(slippery.find("verdict: missing"), std::string::npos)
        << slippery << read_file(dir / "slippery_plate.log");
    EXPECT_NE(slippery.find("plate_friction is most likely missing"), std::string::npos)
        << slippery;
    const std::string repeat = read_file(dir / "out_reference_repeat/diagnose.txt");
    EXPECT_NE(repeat.find("verdict: nothing_missing"), std::string::npos)
        << repeat << read_file(dir / "reference_repeat.log");
    EXPECT_NE(repeat.find("Nothing new"), std::string::npos) << repeat;
}
