// Insertion regions, counts and masses, rates, sieve classes; sinks.
#include "core/insertion.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "../physics/test_world.hpp"
#include "core/sink.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

World empty_world() {
    World w;
    w.set_particle_model(seed_law());
    return w;
}

}  // namespace

TEST(insertion, cylinder_region_holds_every_particle) {
    World w = empty_world();
    InsertionSpec s;
    s.region = InsertionRegion::make_cylinder(Vec3(0.1, 0.2, 0.3), 0.05, 0.1);
    s.sizes = {{0.004, 0.004, 1}};
    s.count = 300;
    Insertion ins(s);
    ins(w);
    ASSERT_EQ(w.particles.size(), 300u);
    for (std::size_t i = 0; i < w.particles.size(); ++i) {
        const Vec3 d = w.particles.x[i] - Vec3(0.1, 0.2, 0.3);
        EXPECT_LE(d.head<2>().norm(), 0.05 - 0.004 + 1e-12);
        EXPECT_GE(d.z(), 0.004 - 1e-12);
        EXPECT_LE(d.z(), 0.1 - 0.004 + 1e-12);
    }
}

TEST(insertion, a_fixed_mass_stops_within_one_particle_of_the_target) {
    World w = empty_world();
    InsertionSpec s;
    s.region = InsertionRegion::make_box(Vec3::Zero(), Vec3(0.3, 0.3, 0.3));
    s.sizes = {{0.004, 0.004, 0.5}, {0.002, 0.002, 0.5}};
    s.mass = 0.5;  // kg
    Insertion ins(s);
    ins(w);
    double m = 0;
    for (std::size_t i = 0; i < w.particles.size(); ++i) m += w.particles.mass(i);
    EXPECT_NEAR(m, ins.inserted_mass(), 1e-12);
    EXPECT_GE(m, 0.5);
    EXPECT_LT(m, 0.5 + sphere_mass(0.004, 2500));
    EXPECT_TRUE(ins.finished());
}

TEST(insertion, mass_rate_feeds_at_the_rate_and_records_birth_times) {
    World w = empty_world();
    InsertionSpec s;
    s.region = InsertionRegion::make_box(Vec3::Zero(), Vec3(0.5, 0.5, 0.5));
    s.sizes = {{0.003, 0.003, 1}};
    s.mass = 10;
    s.rate = 2.0;  // kg/s
    s.every = 0.01;
    Insertion ins(s);
    for (int k = 0; k <= 50; ++k) {  // 0.5 s, an event every 0.01 s
        w.time = 0.01 * k;
        ins(w);
    }
    EXPECT_NEAR(ins.inserted_mass(), 2.0 * 0.5, sphere_mass(0.003, 2500));
    EXPECT_DOUBLE_EQ(w.particles.cold.birth_time.front(), 0.01);  // nothing is due at t = 0
    EXPECT_DOUBLE_EQ(w.particles.cold.birth_time.back(), 0.5);
}

// A feed into a region that cannot hold what its rate asks for: the spheres
// stay where they are born (no gravity is stepped here), so a box that holds a
// few hundred 3 mm spheres is full after a few events of 2 kg/s.
namespace {
InsertionSpec feed_into_a_small_box(double rate) {
    InsertionSpec s;
    s.name = "feed";
    s.origin = "case.toml:12: insertions[0].region";
    s.region = InsertionRegion::make_box(Vec3::Zero(), Vec3(0.03, 0.03, 0.03));
    s.sizes = {{0.0015, 0.0015, 1}};
    s.mass = 10;
    s.rate = rate;  // kg/s
    s.every = 0.01;
    return s;
}
}  // namespace

TEST(insertion, a_feed_that_falls_behind_says_so_when_it_does) {
    World w = empty_world();
    Insertion ins(feed_into_a_small_box(2.0));
    double behind_at = -1;
    for (int k = 0; k <= 50 && behind_at < 0; ++k) {
        w.time = 0.01 * k;
        ins(w);
        const std::string warning = ins.take_warning();
        if (warning.empty()) continue;
        behind_at = w.time;
        EXPECT_NE(warning.find("insertion feed fell behind"), std::string::npos) << warning;
        EXPECT_NE(warning.find("case.toml:12"), std::string::npos) << warning;
    }
    ASSERT_GT(behind_at, 0);
    EXPECT_TRUE(ins.fell_behind());
    EXPECT_TRUE(ins.take_warning().empty());  // said once
    // What it had then is less than was due by more than one event's 20 g.
    EXPECT_LT(ins.inserted_mass(), 2.0 * behind_at - 0.02);
    EXPECT_NE(ins.report().find("BEHIND from t = "), std::string::npos) << ins.report();
    // The 27 cm^3 box holds about a third of its volume in spheres, 25 g.
    EXPECT_LT(ins.inserted_mass(), 2500 * 27e-6 * 0.45);
}

TEST(insertion, a_strict_feed_that_falls_behind_stops_the_run) {
    World w = empty_world();
    InsertionSpec s = feed_into_a_small_box(2.0);
    s.strict = true;
    Insertion ins(s);
    bool stopped = false;
    for (int k = 0; k <= 50 && !stopped; ++k) {
        w.time = 0.01 * k;
        try {
            ins(w);
        } catch (const SimulationError& e) {
            stopped = true;
            EXPECT_NE(std::string(e.what()).find("strict = true"), std::string::npos) << e.what();
        }
    }
    EXPECT_TRUE(stopped);
}

TEST(insertion, a_feed_the_region_can_hold_is_on_time) {
    World w = empty_world();
    Insertion ins(feed_into_a_small_box(0.1));  // 1 g per event: the box fills after 0.25 s
    for (int k = 0; k <= 10; ++k) {
        w.time = 0.01 * k;
        ins(w);
        EXPECT_TRUE(ins.take_warning().empty());
    }
    EXPECT_FALSE(ins.fell_behind());
    EXPECT_NE(ins.report().find("on time"), std::string::npos) << ins.report();
    EXPECT_NEAR(ins.inserted_mass(), 0.1 * 0.1, sphere_mass(0.0015, 2500));
}

TEST(insertion, sieve_classes_by_mass_fraction) {
    World w = empty_world();
    InsertionSpec s;
    s.region = InsertionRegion::make_box(Vec3::Zero(), Vec3(1, 1, 1));
    s.sizes = {{0.001, 0.002, 0.25},
               {0.003, 0.004, 0.75}};  // radii: 2-4 mm and 6-8 mm sieve classes
    s.by_mass = true;
    s.count = 20000;
    Insertion ins(s);
    ins(w);
    double small = 0, large = 0;
    for (std::size_t i = 0; i < w.particles.size(); ++i) {
        const double r = w.particles.radius[i];
        ASSERT_TRUE((r >= 0.001 && r <= 0.002) || (r >= 0.003 && r <= 0.004)) << r;
        (r <= 0.002 ? small : large) += w.particles.mass(i);
    }
    // 20000 draws: the large class holds ~2000 particles, so its mass share is
    // known to about 2% (1/sqrt(2000)); 4% is two standard deviations.
    EXPECT_NEAR(large / (small + large), 0.75, 0.04);
}

TEST(sink, plane_and_box_sinks_remove_particles_and_count_their_mass) {
    World w = empty_world();
    w.gravity = Vec3::Zero();
    for (int k = 0; k < 10; ++k)
        w.particles.add(Vec3(0.01 * k, 0, 0), Vec3(1, 0, 0), 0.002, 2500, 0);
    SinkSpec beyond;
    beyond.shape = SinkSpec::beyond_plane;
    beyond.point = Vec3(0.055, 0, 0);
    beyond.normal = Vec3(1, 0, 0);
    Sink plane(beyond);
    SinkSpec boxed;
    boxed.lo = Vec3(-0.001, -1, -1);
    boxed.hi = Vec3(0.011, 1, 1);
    Sink box(boxed);
    plane(w);
    box(w);
    EXPECT_EQ(w.particles.size(), 10u - 4u - 2u);  // x = 0.06..0.09 beyond; 0 and 0.01 in the box
    EXPECT_EQ(plane.count_out(), 4u);
    EXPECT_NEAR(plane.mass_out(), 4 * sphere_mass(0.002, 2500), 1e-15);
    EXPECT_EQ(box.count_out(), 2u);
    w.run(10);  // the world goes on with the rest
    EXPECT_EQ(w.particles.size(), 4u);
}
