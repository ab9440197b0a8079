// Invalid physical values give an InputError naming the value; no crash, no NaN.
#include <gtest/gtest.h>

#include "../physics/test_world.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/insertion.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

// The error message of fn(), or "" when it does not throw InputError.
template <class Fn>
std::string error_of(Fn&& fn) {
    try {
        fn();
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(bad_input, negative_friction_names_the_parameter) {
    auto m = error_of([] {
        law({{"voigt_normal", {{"stiffness", "1000"}, {"restitution", "0.5"}}},
             {"tangential_spring", {{"stiffness", "1"}, {"friction", "-0.1"}}}});
    });
    EXPECT_NE(m.find("tangential_spring.friction"), std::string::npos) << m;
}

TEST(bad_input, the_rolling_springs_parameters_without_the_spring_name_the_parameter) {
    for (const char* key : {"stiffness_ratio", "damping_ratio"}) {
        auto m = error_of([&] {
            law({{"voigt_normal", {{"stiffness", "1000"}, {"restitution", "0.5"}}},
                 {"rolling_friction",
                  {{"coefficient", "0.1"}, {"at_rest", "none"}, {key, "0.3"}}}});
        });
        EXPECT_NE(m.find(std::string("rolling_friction.") + key), std::string::npos) << m;
        EXPECT_NE(m.find("at_rest"), std::string::npos) << m;
    }
    // With the spring, or without the keys, the law is made.
    EXPECT_EQ(error_of([] {
                  law({{"voigt_normal", {{"stiffness", "1000"}, {"restitution", "0.5"}}},
                       {"rolling_friction", {{"coefficient", "0.1"}, {"at_rest", "none"}}}});
                  law({{"voigt_normal", {{"stiffness", "1000"}, {"restitution", "0.5"}}},
                       {"rolling_friction", {{"coefficient", "0.1"}, {"stiffness_ratio", "0.3"}}}});
              }),
              "");
}

TEST(bad_input, restitution_outside_zero_one) {
    for (const char* e : {"1.5", "0", "-0.2"}) {
        auto m = error_of([&] {
            law({{"voigt_normal", {{"stiffness", "1000"}, {"restitution", e}}}});
        });
        EXPECT_NE(m.find("voigt_normal.restitution"), std::string::npos) << m;
    }
}

TEST(bad_input, damping_and_restitution_together_or_neither) {
    EXPECT_NE(
        error_of([] {
            law({{"voigt_normal", {{"stiffness", "1"}, {"restitution", "0.5"}, {"damping", "1"}}}});
        }),
        "");
    EXPECT_NE(error_of([] { law({{"voigt_normal", {{"stiffness", "1"}}}}); }), "");
}

TEST(bad_input, unknown_effect_and_parameter_suggest_the_nearest) {
    auto m = error_of([] { law({{"voigt_normall", {{"stiffness", "1"}}}}); });
    EXPECT_NE(m.find("voigt_normal\""), std::string::npos) << m;
    m = error_of([] { law({{"voigt_normal", {{"stifness", "1"}, {"restitution", "0.5"}}}}); });
    EXPECT_NE(m.find("\"stiffness\""), std::string::npos) << m;
}

TEST(bad_input, wrong_unit_on_a_parameter) {
    auto m = error_of([] {
        law({{"voigt_normal", {{"stiffness", "2000 N"}, {"restitution", "0.5"}}}});
    });
    EXPECT_NE(m.find("expected N/m"), std::string::npos) << m;
}

TEST(bad_input, law_without_normal_effect) {
    auto m = error_of([] { law({{"adhesion", {{"force", "0.01"}}}}); });
    EXPECT_NE(m.find("normal effect"), std::string::npos) << m;
}

TEST(bad_input, negative_radius_or_density) {
    Particles p;
    EXPECT_NE(error_of([&] { p.add(Vec3::Zero(), Vec3::Zero(), -0.001, 2500, 0); }).find("radius"),
              std::string::npos);
    EXPECT_NE(error_of([&] { p.add(Vec3::Zero(), Vec3::Zero(), 0.001, -2500, 0); }).find("density"),
              std::string::npos);
    EXPECT_NE(error_of([&] { p.add(Vec3(NAN, 0, 0), Vec3::Zero(), 0.001, 2500, 0); }), "");
    EXPECT_EQ(p.size(), 0u);
    InsertionSpec spec;
    spec.region = InsertionRegion::make_box(Vec3::Zero(), Vec3(1, 1, 1));
    spec.sizes = {{-0.01, -0.01, 1}};
    spec.count = 1;
    EXPECT_NE(error_of([&] { Insertion b(spec); }).find("radius"), std::string::npos);
}

TEST(time_step, too_large_names_run_dt_and_the_stiffness) {
    World w = floor_world(seed_law(), 1e-3);
    const double m = sphere_mass(0.004, 2500);
    auto msg = error_of([&] { w.check_time_step(m); });
    EXPECT_NE(msg.find("run.dt"), std::string::npos) << msg;
    EXPECT_NE(msg.find("stiffness"), std::string::npos) << msg;
    w.dt = w.contact_time(m).seconds / World::auto_steps_per_contact;
    EXPECT_EQ(error_of([&] { w.check_time_step(m); }), "");
}

TEST(time_step, contact_time_is_the_voigt_period_of_the_lightest_pair) {
    World w =
        floor_world(law({{"voigt_normal", {{"stiffness", "2000"}, {"restitution", "1"}}}}), 1e-5);
    const double m = sphere_mass(0.004, 2500);
    // Two equal spheres (m* = m/2) have a shorter contact than one on a wall (m* = m).
    EXPECT_NEAR(w.contact_time(m).seconds, pi * std::sqrt(0.5 * m / 2000), 1e-12);
}
