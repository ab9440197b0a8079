// The angle-of-repose observable on synthetic heaps of known angle: cones of
// packed spheres (a simple cubic lattice, and the same shaken at random) on a
// 100 mm pipe. 1 mm spheres make the lattice steps small against the 35 mm of
// flank that is fitted, so the fit must land within a degree (the bound).
#include "analysis/angle_of_repose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/particles.hpp"
#include "core/random.hpp"

using namespace sinterdem;

namespace {

constexpr double r = 0.001, rim = 0.05, top = 0.2;

// Spheres on a lattice of spacing 2r inside a cone of the given angle standing on
// the pipe's top; `shake` moves each by up to that fraction of r.
Particles cone_heap(double angle_deg, double shake, std::uint64_t seed) {
    Particles p;
    Random rnd(seed);
    const double t = std::tan(angle_deg * std::numbers::pi / 180), d = 2 * r;
    for (double x = -rim; x <= rim; x += d)
        for (double y = -rim; y <= rim; y += d)
            for (double z = top + r; z < top + rim * t; z += d) {
                Vec3 c(x, y, z);
                if (shake > 0)
                    c += shake * r *
                         Vec3(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1));
                const double rho = c.head<2>().norm();
                if (rho > rim - r || c.z() < top + r) continue;
                if (c.z() + r <= top + (rim - rho) * t) p.add(c, Vec3::Zero(), r, 2500, 0);
            }
    // Spilled particles on the floor below, and a hopper's content high above the
    // pipe (more than two rim radii up), must not count.
    for (int k = 0; k < 50; ++k) p.add(Vec3(0.08 + 0.002 * k, 0, 0.001), Vec3::Zero(), r, 2500, 0);
    for (int k = 0; k < 50; ++k)
        p.add(Vec3(0.001 * (k % 7), 0.001 * (k / 7), top + 0.15), Vec3::Zero(), r, 2500, 0);
    return p;
}

}  // namespace

TEST(angle_of_repose, cone_of_packed_spheres_within_a_degree) {
    const HeapGeometry g{Vec3::Zero(), top, rim};
    for (double angle : {20.0, 30.0, 36.5, 48.4}) {
        for (double shake : {0.0, 0.3}) {
            const AngleOfRepose a = angle_of_repose(cone_heap(angle, shake, 5), g);
            ASSERT_TRUE(a.valid);
            EXPECT_NEAR(a.mean_deg, angle, 1.0) << "cone of " << angle << " deg, shake " << shake;
            for (double side : a.sides_deg) EXPECT_NEAR(side, angle, 2.5) << angle;
            EXPECT_LT(a.spread_deg, 2.0);
            EXPECT_EQ(a.by_direction_deg.size(), 36u);
        }
    }
}

TEST(angle_of_repose, lopsided_heap_shows_in_the_sides_and_the_spread) {
    // Steeper on the +x side than on -x: the sides differ and the spread grows.
    Particles p;
    const double d = 2 * r;
    for (double x = -rim; x <= rim; x += d)
        for (double y = -rim; y <= rim; y += d)
            for (double z = top + r; z < top + rim; z += d) {
                const double rho = std::hypot(x, y);
                if (rho > rim - r) continue;
                const double t = std::tan((x > 0 ? 40.0 : 25.0) * std::numbers::pi / 180);
                if (z + r <= top + (rim - rho) * t) p.add(Vec3(x, y, z), Vec3::Zero(), r, 2500, 0);
            }
    const AngleOfRepose a = angle_of_repose(p, {Vec3::Zero(), top, rim});
    ASSERT_TRUE(a.valid);
    EXPECT_NEAR(a.sides_deg[0], 40, 1.5);
    EXPECT_NEAR(a.sides_deg[2], 25, 1.5);
    EXPECT_GT(a.spread_deg, 4.0);
}

TEST(angle_of_repose, no_heap_is_not_valid) {
    Particles p;
    p.add(Vec3(0, 0, 0.001), Vec3::Zero(), r, 2500, 0);
    EXPECT_FALSE(angle_of_repose(p, {Vec3::Zero(), top, rim}).valid);
}

// The rim-to-top reading atan(H / R): a cone reads its own angle (the lattice
// puts the highest top up to one diameter, 2 mm, below the cone's tip: at most
// 1.2 degrees on these cones), and a flat-topped cake 40 mm tall over the
// whole pipe reads atan(40/50) = 38.7 degrees where the flank fit sees its flat top.
TEST(angle_of_repose, rim_to_top_reading_of_a_cone_and_of_a_cake) {
    const HeapGeometry g{Vec3::Zero(), top, rim};
    for (double angle : {30.0, 48.4}) {
        const AngleOfRepose a = angle_of_repose(cone_heap(angle, 0.0, 5), g);
        EXPECT_NEAR(a.apex_deg, angle, 1.5) << "cone of " << angle << " deg";
    }
    Particles cake;
    const double d = 2 * r;
    for (double x = -rim; x <= rim; x += d)
        for (double y = -rim; y <= rim; y += d)
            for (double z = top + r; z + r <= top + 0.04 + 1e-9; z += d)
                if (std::hypot(x, y) <= rim - r) cake.add(Vec3(x, y, z), Vec3::Zero(), r, 2500, 0);
    const AngleOfRepose a = angle_of_repose(cake, g);
    ASSERT_TRUE(a.valid);
    EXPECT_LT(a.mean_deg, 5.0);
    EXPECT_NEAR(a.apex_deg, std::atan(0.04 / rim) * 180 / std::numbers::pi, 0.5);
}
