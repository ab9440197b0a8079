// The stream-fed angle-of-repose case (cases/aor/aor_stream.toml) scaled down
// to 0.02 kg of 2 mm spheres poured from a stream 20 mm across: with the seed's
// 12 mN at once every sphere stays where it lands, and the pour stands as a
// steep cone (50 to 54 degrees over seeds 1-3 when this test was made, every
// sphere on the pipe; the full 0.3 kg from the
// full 98 mm stream sets as a flat cake of 5 degrees, every sphere on the
// pipe, cases/aor/table1/README.md); with the force built up over 20 ms of
// rest (adhesion.build_time) the feed flows before it sets, spreads over the
// pipe (3.6 to 4.0 degrees) and sheds a fifth of it over the rim (the full case: a cone of
// 24 to 29 degrees that sheds). The bounds leave 15 degrees each way.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "../csv.hpp"
#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::last_line;
using sinterdem::testing::read_file;
using sinterdem::testing::split;

namespace {

struct Deposit {
    double angle = NAN;
    double on_pipe = 0, inserted = 0;
};

Deposit run_small_stream(const std::string& name, const std::string& set) {
    const fs::path dir = fs::temp_directory_path() / ("sinterdem_aor_stream_" + name);
    fs::remove_all(dir);
    const std::string cmd =
        std::string(SINTERDEM_BINARY) + " run " + SINTERDEM_SOURCE_DIR +
        "/cases/aor/aor_stream.toml --quiet --set insertions.0.mass=\"0.02 kg\" "
        "--set insertions.0.mass_rate=\"0.1 kg/s\" "
        "--set insertions.0.region.radius=\"10 mm\" "
        "--set run.duration=\"0.5 s\" --set output.vtk_every=\"0.5 s\" "
        "--set run.threads=1 " +
        set + " --out " + dir.string() + " > " + dir.string() + ".log 2>&1";
    Deposit d;
    if (std::system(cmd.c_str()) != 0) {
        ADD_FAILURE() << read_file(dir.string() + ".log");
        return d;
    }
    const auto aor = split(last_line(read_file(dir / "probe_aor.csv")));
    const auto stats = split(last_line(read_file(dir / "stats.csv")));
    EXPECT_EQ(aor.size(), 9u);
    if (aor.size() == 9u) {
        d.angle = std::stod(aor[1]);
        d.on_pipe = std::stod(aor[7]);
    }
    d.inserted = std::stod(stats[2]);
    fs::remove_all(dir);
    return d;
}

}  // namespace

TEST(aor_stream, built_up_adhesion_lets_the_2mm_feed_flow_before_it_sets) {
    const Deposit set = run_small_stream("seed", "");
    const Deposit flows =
        run_small_stream("built_up", "--set contact.adhesion.build_time=\"20 ms\"");
    EXPECT_GT(set.on_pipe, 0.98 * set.inserted) << set.on_pipe << " of " << set.inserted;
    EXPECT_LT(flows.on_pipe, 0.9 * flows.inserted) << flows.on_pipe << " of " << flows.inserted;
    EXPECT_GT(set.angle, 37) << "at once: " << set.angle;
    EXPECT_LT(flows.angle, 19) << "built up: " << flows.angle;
}
