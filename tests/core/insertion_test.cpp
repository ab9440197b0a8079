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
