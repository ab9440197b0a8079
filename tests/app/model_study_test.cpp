// The model against measurements, on data with a hidden effect. The rolling
// test (cases/rolling/: one sphere set down at 0.5 m/s on a plate, its runout)
// at six diameters makes synthetic measurements with an effect the working
// model lacks, with Gaussian noise of 3 mm: a constant adhesion force in one
// test, a stronger rolling resistance in the other. Then:
//  - compare must find the working model far off: chi2/dof well above 1;
//  - diagnose, among three candidates (adhesion, rolling resistance and
//    restitution, which changes nothing for a rolling sphere), must rank the
//    hidden one first: the two effects slow the sphere alike at 10 mm but not
//    at 4 mm (adhesion presses a light sphere relatively harder), so only the
//    right one fits every size;
//  - calibrate with it added must recover the hidden strength within three of
//    its reported standard errors, with a standard error under 25% of it (the
//    truth runs on seeds of its own, 1001 and 1002, so the model's seed-to-seed
//    scatter, 1-4 mm of runout, does not cancel against the data's: the hidden
//    adhesion comes back as 0.89 +- 0.13 mN for 0.7), and bring chi2/dof to about 1 (below
//    2.5: with 4 degrees of freedom chi2/dof exceeds 2.5 with probability 4%;
//    the noise is seeded, so the test does not flicker), and predict the row
//    held out of the fit within three standard uncertainties.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "../csv.hpp"
#include "../read_file.hpp"

namespace fs = std::filesystem;
using sinterdem::testing::read_file;
using sinterdem::testing::split;

namespace {

struct Result {
    int code;
    std::string out;
};

Result sinterdem_cmd(const fs::path& dir, const std::string& args) {
    const std::string cmd =
        "cd " + dir.string() + " && " + SINTERDEM_BINARY + " " + args + " > out.txt 2>&1";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(dir / "out.txt")};
}

fs::path make_study(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / ("sinterdem_model_study_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "rows.csv") << "observable,diameter_mm,value,uncertainty,source\n"
                                       "runout_m,4,0,1,t\nrunout_m,5,0,1,t\nrunout_m,6,0,1,t\n"
                                       "runout_m,7,0,1,t\nrunout_m,8,0,1,t\nrunout_m,10,0,1,t\n";
    const std::string study =
        "case = \"" + std::string(SINTERDEM_SOURCE_DIR) +
        "/cases/rolling/rolling.toml\"\n"
        "measurements = \"measured.csv\"\nout = \"study\"\nseeds = [1, 2]\n"
        "jobs = 2\nhold_out = [7]\n"
        "[conditions.diameter_mm]\nkeys = [\"insertions.0.sizes.0.diameter\"]\n"
        "unit = \"mm\"\n"
        "[observables.runout_m]\nprobe = \"runout\"\ncolumn = \"x_m\"\n"
        "[[candidates]]\nname = \"adhesion\"\nkey = \"contact.adhesion.force\"\n"
        "unit = \"mN\"\nstrengths = [0.5, 1.0]\n"
        "[[candidates]]\nname = \"rolling_resistance\"\n"
        "key = \"contact.rolling_friction.coefficient\"\n"
        "strengths = [0.075, 0.1]\n"
        "[[candidates]]\nname = \"restitution\"\n"
        "key = \"contact.voigt_normal.restitution\"\nstrengths = [0.6]\n";
    std::ofstream(dir / "study.toml") << study;
    std::string rows = study;
    rows.replace(rows.find("measured.csv"), 12, "rows.csv");
    std::ofstream(dir / "rows.toml") << rows;
    return dir;
}

// compare prints "chi2/dof = <chi2> / <rows> = <chi2/dof>; ...".
double printed_chi2_dof(const std::string& out) {
    const auto at = out.find("chi2/dof = ");
    if (at == std::string::npos) return NAN;
    const auto eq = out.find(" = ", at + 11);
    return eq == std::string::npos ? NAN : std::stod(out.substr(eq + 3));
}

void hidden_effect_is_found_and_recovered(const std::string& name, const std::string& hidden,
                                          const std::string& candidate, double strength) {
    const fs::path dir = make_study(name);
    auto r = sinterdem_cmd(
        dir, "synth rows.toml --hidden '" + hidden + "' --noise 0.003 --seed 5 --out measured.csv");
    ASSERT_EQ(r.code, 0) << r.out;

    r = sinterdem_cmd(dir, "compare study.toml");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_GT(printed_chi2_dof(r.out), 10) << r.out;  // the working model is far off

    r = sinterdem_cmd(dir, "diagnose study.toml");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto ranking = read_file(dir / "study/diagnose_ranking.csv");
    const auto second_line = ranking.substr(ranking.find('\n') + 1);
    EXPECT_EQ(split(second_line.substr(0, second_line.find('\n')))[0], candidate) << ranking;
    EXPECT_NE(r.out.find(candidate + " is most likely missing"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("restitution changes nothing measurable"), std::string::npos) << r.out;

    r = sinterdem_cmd(dir, "calibrate study.toml --with " + candidate);
    ASSERT_EQ(r.code, 0) << r.out;
    const auto fit = read_file(dir / "study/calibrate.csv");
    const auto cells = split(fit.substr(fit.find('\n') + 1, fit.find('\n', fit.find('\n') + 1)));
    ASSERT_EQ(cells[0], candidate) << fit;
    const double value = std::stod(cells[1]), sigma = std::stod(cells[2]);
    EXPECT_NEAR(value, strength, 3 * sigma) << fit;
    EXPECT_LT(sigma, 0.25 * strength) << fit;
    const double after = std::stod(fit.substr(fit.find("# chi2_dof_after,") + 17));
    EXPECT_LT(after, 2.5) << fit;
    // Line 7 (the 8 mm row) was held out of the fit: the fitted model predicts
    // it within 3 standard uncertainties.
    const double held = std::stod(fit.substr(fit.find("# held_out_chi2_per_row,") + 24));
    EXPECT_LT(held, 9.0) << fit;
    // The surrogate method, on the same runs' seeds, finds the same strength.
    r = sinterdem_cmd(dir, "calibrate study.toml --with " + candidate + " --method surrogate");
    ASSERT_EQ(r.code, 0) << r.out;
    const auto sfit = read_file(dir / "study/calibrate.csv");
    const auto scells =
        split(sfit.substr(sfit.find('\n') + 1, sfit.find('\n', sfit.find('\n') + 1)));
    ASSERT_EQ(scells[0], candidate) << sfit;
    EXPECT_NEAR(std::stod(scells[1]), strength, 3 * std::stod(scells[2])) << sfit << r.out;
    EXPECT_LT(std::stod(scells[2]), 0.25 * strength) << sfit;
    EXPECT_LT(std::stod(sfit.substr(sfit.find("# chi2_dof_after,") + 17)), 2.5) << sfit;
    // The ledger holds the compare and the calibrate, the error falling.
    const std::string ledger = read_file(dir / "study/ledger.csv");
    EXPECT_NE(ledger.find(",compare,"), std::string::npos) << ledger;
    EXPECT_NE(ledger.find(",calibrate," + candidate), std::string::npos) << ledger;
    fs::remove_all(dir);
}

// Writes the measurements, runs the command and expects exit code 2 and `message`.
void expect_refused(const fs::path& dir, const std::string& measured, const std::string& command,
                    const std::string& message) {
    std::ofstream(dir / "measured.csv") << measured;
    const auto r = sinterdem_cmd(dir, command);
    EXPECT_EQ(r.code, 2) << command;
    EXPECT_NE(r.out.find(message), std::string::npos) << r.out;
}

}  // namespace

TEST(model_study, hidden_adhesion_is_diagnosed_and_calibrated) {
    hidden_effect_is_found_and_recovered("adhesion", "contact.adhesion.force=\"0.7 mN\"",
                                         "adhesion", 0.7);
}

TEST(model_study, hidden_rolling_resistance_is_diagnosed_and_calibrated) {
    hidden_effect_is_found_and_recovered("rolling", "contact.rolling_friction.coefficient=0.08",
                                         "rolling_resistance", 0.08);
}

// The negative control: measurements made by the working model itself (its
// own seeds, disjoint from the model's, and 3 mm of noise) must be judged
// consistent with the noise by compare, and diagnose must say nothing is
// missing, with no candidate's drop significant.
TEST(model_study, data_from_the_working_model_itself_say_nothing_is_missing) {
    const fs::path dir = make_study("control");
    auto r = sinterdem_cmd(dir, "synth rows.toml --noise 0.003 --seed 5 --out measured.csv");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(read_file(dir / "measured.csv").find("--seeds 1001 1002"), std::string::npos);
    r = sinterdem_cmd(dir, "compare study.toml");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("the model is consistent with the noise"), std::string::npos) << r.out;
    r = sinterdem_cmd(dir, "diagnose study.toml");
    ASSERT_EQ(r.code, 0) << r.out;
    EXPECT_NE(read_file(dir / "study/diagnose.txt").find("verdict: nothing_missing"),
              std::string::npos)
        << r.out;
    const auto ranking = read_file(dir / "study/diagnose_ranking.csv");
    for (std::size_t at = ranking.find('\n') + 1; at < ranking.size();
         at = ranking.find('\n', at) + 1) {
        const auto cells = split(ranking.substr(at, ranking.find('\n', at) - at));
        ASSERT_GE(cells.size(), 5u) << ranking;
        EXPECT_EQ(cells[4], "0") << cells[0] << " is called significant:\n" << ranking;
    }
    // The truth may not share the model's seeds.
    r = sinterdem_cmd(dir, "synth rows.toml --seeds 2 --out other.csv");
    EXPECT_EQ(r.code, 2) << r.out;
    EXPECT_NE(r.out.find("seed 2 is one of the model's"), std::string::npos) << r.out;
    fs::remove_all(dir);
}

TEST(model_study, bad_studies_are_refused_with_the_file_and_line) {
    const fs::path dir = make_study("bad");
    const std::string header = "observable,diameter_mm,value,uncertainty\n";
    expect_refused(dir, header + "runout_m,4,0.1,0.003\nspeed,6,0.1,0.003\n", "compare study.toml",
                   "measured.csv:3: unknown observable \"speed\"");
    expect_refused(dir,
                   "observable,diameter_mm,moisture,value,uncertainty\nrunout_m,4,7,0.1,0.003\n",
                   "compare study.toml", "the condition column \"moisture\" has no case key");
    expect_refused(dir, header + "runout_m,4,0.1,0.003\n",
                   "calibrate study.toml --with adhesion --with rolling_resistance",
                   "1 measurements in the fit for 2 parameters");
    expect_refused(dir, header + "runout_m,4,0.1,0.003\nrunout_m,6,nan,0.003\n",
                   "compare study.toml", "measured.csv:3: value \"nan\" is not a finite number");

    // Runs that give no number (here: a probe column that does not exist) stay
    // in the table as failed, and chi2 is over the rows that have a value.
    std::ofstream(dir / "measured.csv") << header << "runout_m,4,0.1,0.003\n";
    std::string text = read_file(dir / "study.toml");
    text.replace(text.find("column = \"x_m\""), 14, "column = \"x_mm\"");
    std::ofstream(dir / "study.toml") << text;
    const auto r = sinterdem_cmd(dir, "compare study.toml");
    EXPECT_EQ(r.code, 0) << r.out;
    EXPECT_NE(r.out.find("failed (2 runs)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("chi2/dof = 0 / 0"), std::string::npos) << r.out;
    fs::remove_all(dir);
}
