// The capillary bridge (Willett et al. 2000, Eq. (12); rupture after Lian et
// al. 1993) against its closed form: the force against the gap between two
// spheres and between a sphere and a wall, the rupture distance, the
// hysteresis (formed on contact only, gone once broken), and pairs whose gap
// is wider than the skin (the lists reach as far as the bridge). The spheres
// are made so heavy (1e9 kg/m^3) that a step moves them by less than 1e-15 m:
// across a gap the force read after a step is the law's at the place set, to
// round-off (tolerance 1e-9 of the force at contact). A world's first step
// computes its forces before its first kick, so each world takes one step
// apart before the forces are read: a sphere set at rest with no force then
// stays at rest through the kick, and the normal dashpot sees no speed.
#include <gtest/gtest.h>

#include "mesh/mesh_wall.hpp"
#include "mesh/shapes.hpp"
#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr double r = 0.002, heavy = 1e9, kn = 5000, gamma_ = 0.072, volume = 2e-10;
constexpr double theta = 0.3;  // rad
const double s_c = (1 + theta / 2) * std::cbrt(volume);

std::shared_ptr<const ContactLaw> wet_law() {
    return law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
                {"tangential_spring", {{"stiffness", "1000"}, {"friction", "0.5"}}},
                {"rolling_friction", {{"coefficient", "4.0"}}},
                {"capillary_bridge",
                 {{"surface_tension", num(gamma_)},
                  {"contact_angle", num(theta)},
                  {"volume", num(volume)}}}});
}

// Willett's force at gap s for the Derjaguin radius R.
double willett(double big_r, double s) {
    const double sp = 0.5 * s * std::sqrt(big_r / volume);
    return 2 * pi * big_r * gamma_ * std::cos(theta) / (1 + 2.1 * sp + 10 * sp * sp);
}

// Two equal heavy spheres on the x axis, no gravity.
World pair_world(double skin = 1e-3) {
    World w;
    w.gravity = Vec3::Zero();
    w.dt = 1e-6;
    w.skin = skin;
    w.set_particle_model(wet_law());
    w.particles.add(Vec3(0, 0, 0), Vec3::Zero(), r, heavy, 0);
    w.particles.add(Vec3(2 * r + 2 * s_c, 0, 0), Vec3::Zero(), r, heavy, 1);
    w.step();  // apart: its first forces (see above)
    return w;
}

// Sets the gap between the two spheres (negative: an overlap), at rest, and
// steps once; returns the x force on sphere 1 (positive: pushed away).
double force_at_gap(World& w, double gap) {
    const std::size_t a = index_of(w, 0), b = index_of(w, 1);
    w.particles.x[a] = Vec3(0, 0, 0);
    w.particles.x[b] = Vec3(2 * r + gap, 0, 0);
    // At rest and with no force from before, the step's first half kick and
    // drift leave them where they are.
    for (std::size_t i : {a, b}) {
        w.particles.v[i] = Vec3::Zero();
        w.particles.omega[i] = Vec3::Zero();
        w.particles.force[i] = Vec3::Zero();
    }
    w.step();
    return w.particles.force[index_of(w, 1)].x();
}

}  // namespace

TEST(capillary_bridge, reach_is_the_rupture_distance) {
    EXPECT_NEAR(wet_law()->reach(), s_c, 1e-15);
    // No surface tension, no bridge: nothing reaches beyond contact.
    auto dry = law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
                    {"capillary_bridge", {{"surface_tension", "0"}, {"volume", num(volume)}}}});
    EXPECT_EQ(dry->reach(), 0.0);
}

TEST(capillary_bridge, force_against_gap_between_two_spheres_follows_willett) {
    World w = pair_world();
    const double big_r = 2 * (r / 2);  // Derjaguin radius 2 R*, R* = r/2
    // Touching by d: the spring pushes K d, the bridge pulls its largest force.
    const double d = 1e-6;
    EXPECT_NEAR(force_at_gap(w, -d), kn * d - willett(big_r, 0), 1e-9 * willett(big_r, 0));
    for (double f : {0.01, 0.2, 0.5, 0.9, 0.99}) {
        const double s = f * s_c;
        EXPECT_NEAR(force_at_gap(w, s), -willett(big_r, s), 1e-9 * willett(big_r, 0))
            << "gap " << f << " s_c";
    }
    // The force falls with the gap: at 0.5 s_c it is below a third of the contact force
    // for this volume (a check that the test's gaps are not all in the flat part).
    EXPECT_LT(willett(big_r, 0.5 * s_c), willett(big_r, 0) / 3);
}

TEST(capillary_bridge, breaks_at_the_rupture_distance_and_does_not_form_again_without_contact) {
    World w = pair_world();
    const double big_r = r;
    force_at_gap(w, -1e-6);  // touch: the bridge forms
    EXPECT_NEAR(force_at_gap(w, 0.98 * s_c), -willett(big_r, 0.98 * s_c), 1e-9 * willett(big_r, 0));
    EXPECT_EQ(force_at_gap(w, 1.02 * s_c), 0.0);  // broken
    EXPECT_EQ(force_at_gap(w, 0.5 * s_c), 0.0);   // back within reach, not touching: no bridge
    EXPECT_EQ(force_at_gap(w, 0.01 * s_c), 0.0);
    // Touching again forms it anew.
    force_at_gap(w, -1e-6);
    EXPECT_NEAR(force_at_gap(w, 0.5 * s_c), -willett(big_r, 0.5 * s_c), 1e-9 * willett(big_r, 0));
}

TEST(capillary_bridge, spheres_that_approach_without_touching_feel_nothing) {
    World w = pair_world();
    for (double f : {0.9, 0.5, 0.1}) EXPECT_EQ(force_at_gap(w, f * s_c), 0.0);
}

TEST(capillary_bridge, holds_across_a_gap_wider_than_the_skin_through_rebuilds) {
    // Skin 20 um, s_c about 0.67 mm: the pair is listed across the gap only
    // because the lists reach as far as the bridge. The spheres part at a
    // steady 10 mm/s (the heavy sphere hardly slows), rebuilding the lists
    // every 1000 steps.
    World w = pair_world(2e-5);
    const double big_r = r;
    force_at_gap(w, -1e-6);
    const std::size_t a = index_of(w, 0), b = index_of(w, 1);
    w.particles.x[a] = Vec3(0, 0, 0);
    w.particles.x[b] = Vec3(2 * r, 0, 0);
    w.particles.v[b] = Vec3(0.01, 0, 0);
    const std::uint64_t rebuilds_before = w.rebuilds();
    const int steps = static_cast<int>(0.8 * s_c / 0.01 / w.dt);
    for (int s = 0; s < steps; ++s) w.step();
    const std::size_t i = index_of(w, 1);
    const double gap = w.particles.x[i].x() - w.particles.x[index_of(w, 0)].x() - 2 * r;
    EXPECT_GT(gap, 0.79 * s_c);
    EXPECT_GT(w.rebuilds(), rebuilds_before + 20);
    EXPECT_NEAR(w.particles.force[i].x(), -willett(big_r, gap), 1e-9 * willett(big_r, 0));
}

TEST(capillary_bridge, a_sphere_on_a_wall_feels_twice_the_force_of_two_spheres) {
    // Sphere on a plane: the Derjaguin radius is 2 R (R* = R), so at contact
    // 4 pi R gamma cos(theta); it holds to s_c and breaks there.
    World w = floor_world(wet_law(), 1e-6);
    w.gravity = Vec3::Zero();
    w.particles.add(Vec3(0, 0, r + 2 * s_c), Vec3::Zero(), r, heavy, 0);
    w.step();  // apart: its first forces (see above)
    const double big_r = 2 * r;
    auto at_rest = [&] {
        w.particles.v[0] = Vec3::Zero();
        w.particles.force[0] = Vec3::Zero();
    };
    w.particles.x[0] = Vec3(0, 0, r - 1e-6);
    at_rest();
    w.step();
    EXPECT_NEAR(w.particles.force[0].z(), kn * 1e-6 - willett(big_r, 0), 1e-9 * willett(big_r, 0));
    for (double f : {0.3, 0.97}) {
        w.particles.x[0] = Vec3(0, 0, r + f * s_c);
        at_rest();
        w.step();
        EXPECT_NEAR(w.particles.force[0].z(), -willett(big_r, f * s_c), 1e-9 * willett(big_r, 0))
            << "gap " << f << " s_c";
    }
    w.particles.x[0] = Vec3(0, 0, r + 1.03 * s_c);
    at_rest();
    w.step();
    EXPECT_EQ(w.particles.force[0].z(), 0.0);
    w.particles.x[0] = Vec3(0, 0, r + 0.3 * s_c);
    at_rest();
    w.step();
    EXPECT_EQ(w.particles.force[0].z(), 0.0);  // not formed again without contact
}

TEST(capillary_bridge, a_sphere_hangs_under_a_ceiling_when_the_bridge_outweighs_it) {
    // A 2 mm sphere (weight 0.10 mN) under a ceiling, 4 pi R gamma cos(theta)
    // = 0.86 mN at contact, hangs in contact; with gravity 50 times stronger it falls.
    auto hang = [&](double g) {
        World w;
        w.dt = 2e-6;
        w.gravity = Vec3(0, 0, -g);
        w.set_particle_model(wet_law());
        w.add_wall(std::make_unique<PlaneWall>("ceiling", Vec3::Zero(), -Vec3::UnitZ()));
        w.particles.add(Vec3(0, 0, -r / 2 + 1e-7), Vec3::Zero(), r / 2, 2500, 0);
        w.run(50000);
        return w.particles.x[0].z();
    };
    EXPECT_GT(hang(9.81), -r / 2);             // still touching the ceiling
    EXPECT_LT(hang(50 * 9.81), -r / 2 - s_c);  // fell past the rupture distance
}

TEST(capillary_bridge, on_a_tessellated_floor_as_on_the_plane) {
    // A sphere leaves the floor at 6 cm/s and the bridge pulls it back, over
    // an irregular mesh of triangles
    // smaller than the sphere and over the analytic plane. One bridge, not one
    // per triangle: the two move alike to 1e-9 relative (mesh_contact_test's
    // tolerance: the same point and normal by other arithmetic), with one wall
    // contact (touching or across the gap) whenever the plane has one.
    auto l = wet_law();
    World plane = floor_world(l, 1e-6), mesh;
    mesh.dt = 1e-6;
    mesh.set_particle_model(l);
    mesh.add_wall(std::make_unique<MeshWall>(
        "floor", rectangle_mesh(-0.05, 0.05, -0.05, 0.05, 0, 40, 40, 0.35, 9)));
    for (World* w : {&plane, &mesh}) {
        w->gravity = Vec3::Zero();
        w->particles.add(Vec3(0.0003, 0.0002, r / 2 - 1e-7), Vec3(0.001, 0, 0.06), r / 2, 2500, 0);
    }
    int with_contact = 0;
    for (int s = 0; s < 100000; ++s) {
        plane.step();
        mesh.step();
        ASSERT_EQ(mesh.wall_contacts(), plane.wall_contacts()) << "step " << s;
        with_contact += plane.wall_contacts() > 0;
    }
    EXPECT_GT(with_contact, 50000);  // the bridge held it most of the time
    const double z = plane.particles.x[0].z();
    EXPECT_NEAR(mesh.particles.x[0].z(), z, 1e-9 * z);
    EXPECT_LT(z, r / 2 + s_c);  // still within the bridge's reach
}
