// diagnose against a model whose answer is known in closed form: the runs are
// not simulated but written by a stand-in executor, the angle a linear function
// of the adhesion force (alike at every size) and of the friction (in
// proportion to the size), so that the study layer, which sees only the probe
// files, is tested alone, in milliseconds. When the measurements need the
// adhesion below zero, which the case refuses (a force >= 0), diagnose must
// say so of the candidate it ranks first and name the first candidate whose
// strength the case accepts, if any.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "../test_folder.hpp"
#include "study/model_study.hpp"

namespace fs = std::filesystem;
using namespace sinterdem;

namespace {

// The value a --set gives to key ("X mN" or X), or `fallback`.
double set_value(const std::vector<std::string>& overrides, const std::string& key,
                 double fallback) {
    for (const auto& o : overrides)
        if (o.rfind(key + "=", 0) == 0) {
            std::string v = o.substr(key.size() + 1);
            if (!v.empty() && v.front() == '"') v = v.substr(1);
            return std::stod(v);
        }
    return fallback;
}

// angle = 30 + 0.5 F (mN) + 10 (mu - 0.65) d / 6 mm: what the stand-in runs answer.
void stand_in_runs(const std::vector<RunRequest>& runs) {
    for (const auto& r : runs) {
        fs::create_directories(r.dir);
        std::string joined;
        for (const auto& o : r.overrides) joined += o + "\n";
        std::ofstream(r.dir + "/overrides.txt") << joined;
        const double f = set_value(r.overrides, "contact.adhesion.force", 2.0);
        const double mu = set_value(r.overrides, "contact.tangential_spring.friction", 0.65);
        const double d = set_value(r.overrides, "insertions.0.sizes.0.diameter", 6);
        std::ofstream probe(r.dir + "/probe_aor.csv");
        probe.precision(17);
        probe << "time_s,angle_deg\n1," << 30 + 0.5 * f + 10 * (mu - 0.65) * d / 6 << "\n";
        std::ofstream(r.dir + "/" + std::string(finished_marker)) << "stand-in\n";
    }
}

// The study: the pour case as template (2 mN, friction 0.65), two sizes, the
// given measured angle at both (uncertainty 0.1), the two candidates.
Diagnosis diagnose_for(double measured) {
    const fs::path dir = sinterdem::testing::test_folder("sinterdem_diagnose");
    std::ofstream(dir / "measured.csv") << "observable,diameter_mm,value,uncertainty,source\n"
                                        << "angle_deg,6," << measured << ",0.1,t\n"
                                        << "angle_deg,8," << measured << ",0.1,t\n";
    std::ofstream(dir / "study.toml")
        << "case = \"" << SINTERDEM_SOURCE_DIR << "/cases/pour/pour.toml\"\n"
        << "measurements = \"measured.csv\"\nout = \"out\"\nseeds = [1]\n"
           "[conditions.diameter_mm]\nkeys = [\"insertions.0.sizes.0.diameter\"]\nunit = \"mm\"\n"
           "[observables.angle_deg]\nprobe = \"aor\"\ncolumn = \"angle_deg\"\n"
           "[[candidates]]\nname = \"adhesion\"\nkey = \"contact.adhesion.force\"\nunit = \"mN\"\n"
           "strengths = [1]\n"
           "[[candidates]]\nname = \"friction\"\nkey = \"contact.tangential_spring.friction\"\n"
           "strengths = [0.45]\n";
    const ModelStudy s = read_model_study((dir / "study.toml").string());
    return diagnose(s, working_model(s), stand_in_runs);
}

}  // namespace

TEST(diagnose, a_strength_outside_the_range_of_its_key_is_said) {
    // 21 at both sizes, 10 below the template's 31: adhesion's fingerprint
    // (-0.5 at 1 mN) fits exactly 20 times over, at 2 + 20 (1 - 2) = -18 mN;
    // friction's (-2 and -2.67 at 0.45) best 4.2 times over, at -0.19. The
    // case refuses both.
    const Diagnosis d = diagnose_for(21);
    ASSERT_EQ(d.ranked.size(), 2u);
    EXPECT_EQ(d.ranked[0].name, "adhesion");
    EXPECT_NEAR(d.ranked[0].fraction, 1.0, 1e-9);
    EXPECT_NEAR(d.ranked[0].strength, -18.0, 1e-9);
    EXPECT_NE(d.ranked[0].outside.find("force"), std::string::npos) << d.ranked[0].outside;
    EXPECT_FALSE(d.ranked[1].outside.empty());
    EXPECT_NE(d.sentence.find("refuses adhesion"), std::string::npos) << d.sentence;
    EXPECT_EQ(d.sentence.find("The first candidate within its range"), std::string::npos)
        << d.sentence;
}

TEST(diagnose, the_first_candidate_within_its_range_is_named_after_one_outside_it) {
    // 28.5 at both sizes, 2.5 below: adhesion fits exactly at -3 mN; friction
    // explains less, best 2.5 (2 + 8/3) / (4 + 64/9) = 1.05 times over, at
    // 0.65 - 0.21 = 0.44, which the case accepts.
    const Diagnosis d = diagnose_for(28.5);
    ASSERT_EQ(d.ranked.size(), 2u);
    EXPECT_EQ(d.ranked[0].name, "adhesion");
    EXPECT_FALSE(d.ranked[0].outside.empty());
    EXPECT_TRUE(d.ranked[1].outside.empty()) << d.ranked[1].outside;
    EXPECT_NEAR(d.ranked[1].strength, 0.44, 1e-9);
    EXPECT_NE(d.sentence.find("The first candidate within its range is friction"),
              std::string::npos)
        << d.sentence;
}
