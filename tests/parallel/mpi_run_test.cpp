// `mpirun -np N sinterdem run case.toml` against the run on one process.
//
// The ranks sum each particle's contact forces in another order than one
// process does (their particles are numbered otherwise), so runs agree to
// rounding, not bit for bit; in flowing granular matter that rounding grows
// by about a factor of 100 to 500 per 0.1 s (measured on the charging case:
// 2e-14 m at 0.2 s, 2e-11 m at 0.3 s, 8e-9 m at 0.4 s). The tests therefore
// compare where the growth is still small:
//  - a settled bed of 600 spheres, part of it taken by a sink at the start, fed
//    by an insertion from above, with a porosity map, for 0.05 s: the
//    positions agree to 1e-12 m (measured: 2e-15 m), and the totals (inserted,
//    mass out, the porosity map) are equal;
//  - the small charging case (moving pallet, chute, bar, feed by mass) for
//    0.2 s: positions to 1e-10 m (measured: 2e-14 m), the same particles;
//  - a checkpoint written on 2 ranks resumed on 1 and on 4 ranks reaches the
//    state of the uninterrupted run on 2 ranks (to 1e-12 m).
// A wrong ghost, a lost contact history or a force evaluated twice moves
// particles by far more: the one bug found while writing this (forces
// recomputed after each exchange) moved the settled bed by 6e-7 m.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../csv.hpp"
#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::last_line;
using sinterdem::testing::read_file;
using sinterdem::testing::rows;
using sinterdem::testing::split;

namespace {

const fs::path root = fs::temp_directory_path() / "sinterdem_mpi_test";

// Runs sinterdem on `ranks` processes (1: no mpirun at all).
void run(int ranks, const std::string& args, const fs::path& out,
         const std::string& mode = "--force") {
    const std::string env =
        "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
        "OMPI_MCA_btl_vader_single_copy_mechanism=none ";
    const std::string launch = ranks == 1 ? std::string()
                                          : env + SINTERDEM_MPIEXEC + " --oversubscribe -np " +
                                                std::to_string(ranks) + " ";
    const std::string cmd = launch + SINTERDEM_BINARY + " run " + args + " --quiet --out " +
                            out.string() + " " + mode + " > " + out.string() + ".log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd << "\n" << read_file(out.string() + ".log");
}

struct Sphere {
    std::array<double, 3> x;
    double d;
};

std::vector<Sphere> particles(const fs::path& dir) {
    std::vector<Sphere> out;
    for (const auto& r : rows(read_file(dir / "particles.csv")))
        out.push_back({{std::stod(r[0]), std::stod(r[1]), std::stod(r[2])}, std::stod(r[3])});
    return out;
}

// The largest distance from a sphere of `a` to the sphere of `b` nearest to
// it, of the same diameter (the files are in different orders); every sphere of
// b must be the nearest of exactly one of a.
double largest_offset(const std::vector<Sphere>& a, const std::vector<Sphere>& b) {
    EXPECT_EQ(a.size(), b.size());
    std::vector<int> used(b.size(), 0);
    double worst = 0;
    for (const auto& s : a) {
        double best = 1e300;
        std::size_t k_best = 0;
        for (std::size_t k = 0; k < b.size(); ++k) {
            double d2 = 0;
            for (int c = 0; c < 3; ++c) d2 += (s.x[c] - b[k].x[c]) * (s.x[c] - b[k].x[c]);
            if (d2 < best) {
                best = d2;
                k_best = k;
            }
        }
        if (b.empty()) return 1e300;
        EXPECT_EQ(s.d, b[k_best].d);
        ++used[k_best];
        worst = std::max(worst, std::sqrt(best));
    }
    for (int u : used) EXPECT_EQ(u, 1);
    return worst;
}

// Particles, inserted and mass out at the end (stats.csv).
std::array<double, 3> totals(const fs::path& dir) {
    const auto f = split(last_line(read_file(dir / "stats.csv")));
    return {std::stod(f[1]), std::stod(f[2]), std::stod(f[3])};
}

// A fresh folder per test (ctest runs the tests as processes side by side).
fs::path folder(const std::string& test) {
    const fs::path dir = root / test;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// The case of a settled bed: 600 spheres poured into the box of cases/pour
// (on one process, into dir), at rest, as its [initial] particles.
std::string settled_case(const fs::path& dir) {
    run(1,
        std::string(SINTERDEM_SOURCE_DIR) +
            "/cases/pour/pour.toml --set insertions[0].count=600 --set run.duration=\"0.6 s\" "
            "--set run.threads=1",
        dir / "pour");
    return std::string(SINTERDEM_SOURCE_DIR) +
           "/tests/parallel/settled_bed.toml --set initial.file=" +
           (dir / "pour" / "particles.csv").string();
}

}  // namespace

TEST(mpi_run, settled_bed_with_sink_insertion_and_porosity_matches_one_process) {
    const fs::path dir = folder("settled");
    const std::string args = settled_case(dir);
    run(1, args, dir / "ranks_1");
    const auto serial = particles(dir / "ranks_1");
    const auto t1 = totals(dir / "ranks_1");
    ASSERT_GT(t1[2], 0) << "the sink took nothing: the test would not test it";
    ASSERT_GT(t1[1], 0) << "nothing was inserted";
    const auto porosity_1 = rows(read_file(dir / "ranks_1" / "probe_porosity.csv"));
    ASSERT_FALSE(porosity_1.empty());
    for (int ranks : {2, 4}) {
        const fs::path out = dir / ("ranks_" + std::to_string(ranks));
        run(ranks, args, out);
        EXPECT_LT(largest_offset(serial, particles(out)), 1e-12) << ranks << " ranks";
        EXPECT_EQ(totals(out), t1) << ranks << " ranks";
        const auto porosity = rows(read_file(out / "probe_porosity.csv"));
        ASSERT_EQ(porosity.size(), porosity_1.size());
        for (std::size_t r = 0; r < porosity.size(); ++r)
            for (std::size_t c = 0; c < porosity[r].size(); ++c)
                EXPECT_NEAR(std::stod(porosity[r][c]), std::stod(porosity_1[r][c]), 1e-9)
                    << ranks << " ranks, porosity row " << r << " column " << c;
    }
}

// The particles of each rank, from the run's last lines.
static std::vector<double> per_rank(const fs::path& dir) {
    const std::string log = read_file(dir.string() + ".log");
    const auto at = log.find("particles per rank at the end:");
    std::vector<double> out;
    if (at == std::string::npos) return out;
    std::istringstream line(log.substr(at + 30, log.find('\n', at) - at - 30));
    for (double n; line >> n;) out.push_back(n);
    return out;
}

// The bisection divides the bed by count: on 4 ranks each holds a quarter of
// the particles to within 2% (the cuts fall inside histogram bins of 1/1024 of
// the box, refined by interpolation; a sphere or two per bin).
TEST(mpi_run, bisection_gives_every_rank_its_share) {
    const fs::path dir = folder("balance");
    run(4, settled_case(dir), dir / "ranks_4");
    const auto n = per_rank(dir / "ranks_4");
    ASSERT_EQ(n.size(), 4u) << read_file(dir.string() + "/ranks_4.log");
    const double total = n[0] + n[1] + n[2] + n[3];
    for (double k : n) EXPECT_NEAR(k, total / 4, 0.02 * total / 4) << "of " << total;
}

TEST(mpi_run, charging_case_follows_one_process_on_2_and_4_ranks) {
    const std::string args = std::string(SINTERDEM_SOURCE_DIR) +
                             "/cases/charging/charging_small.toml --set run.duration=\"0.2 s\" "
                             "--set run.threads=1";
    const fs::path dir = folder("charging");
    run(1, args, dir / "ranks_1");
    const auto serial = particles(dir / "ranks_1");
    ASSERT_GT(serial.size(), 100u);
    for (int ranks : {2, 4}) {
        const fs::path out = dir / ("ranks_" + std::to_string(ranks));
        run(ranks, args, out);
        EXPECT_LT(largest_offset(serial, particles(out)), 1e-10) << ranks << " ranks";
        EXPECT_EQ(totals(out), totals(dir / "ranks_1")) << ranks << " ranks";
    }
}

TEST(mpi_run, checkpoint_of_2_ranks_resumes_on_1_and_on_4) {
    const fs::path dir = folder("resume");
    const std::string args = settled_case(dir) + " --set output.checkpoint_every=\"0.03 s\"";
    run(2, args, dir / "whole_2");
    const auto whole = particles(dir / "whole_2");
    for (int ranks : {1, 4}) {
        const fs::path out = dir / ("resumed_on_" + std::to_string(ranks));
        fs::copy(dir / "whole_2", out, fs::copy_options::recursive);
        fs::remove(out / "particles.csv");
        run(ranks, args, out, "--resume");
        EXPECT_LT(largest_offset(whole, particles(out)), 1e-12) << "resumed on " << ranks;
        EXPECT_EQ(totals(out), totals(dir / "whole_2")) << "resumed on " << ranks;
    }
}
