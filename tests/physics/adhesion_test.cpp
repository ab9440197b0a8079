// Constant adhesion, seed Eq. (3): equilibrium overlap K_n d = W + F_0 on a
// plane, pull-off when the pull exceeds F_0, and the choice of normal force that
// caps friction (LimitForce). Equilibria are reached with damping; the
// tolerance 0.1% is far above the residual oscillation after 20 damping times.
#include <gtest/gtest.h>

#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr double r = 0.004, rho = 2500, kn = 2e4, kt = 1e4, g = 9.81;

// The sphere starts at rest with the spring balancing the adhesion alone (d = F_0/K_n).
World adhesive(double f0, const Vec3& gravity, LimitForce limit = LimitForce::repulsive,
               double mu = 0.3) {
    World w = floor_world(
        law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
             {"adhesion", {{"force", num(f0)}}},
             {"tangential_spring", {{"stiffness", num(kt)}, {"friction", num(mu)}}},
             {"rolling_friction", {{"coefficient", "4"}, {"lever", "particle_radius"}}}},
            limit),
        2e-5);
    w.gravity = gravity;
    w.particles.add(Vec3(0, 0, r - f0 / kn), Vec3::Zero(), r, rho, 0);
    return w;
}

}  // namespace

TEST(adhesion, equilibrium_overlap_on_a_plane) {
    const double m = sphere_mass(r, rho), f0 = 2 * m * g;
    World w = adhesive(f0, Vec3(0, 0, -g));
    w.run(20000);
    const double d = r - w.particles.x[0].z();
    EXPECT_NEAR(d, (m * g + f0) / kn, 1e-3 * (m * g + f0) / kn);
}

TEST(adhesion, holds_against_a_pull_below_the_force_and_lets_go_above) {
    const double m = sphere_mass(r, rho);
    // Gravity pointing away from the floor pulls with m g.
    World hold = adhesive(2 * m * g, Vec3(0, 0, g));
    hold.run(20000);
    EXPECT_NEAR(r - hold.particles.x[0].z(), m * g / kn, 1e-3 * m * g / kn);
    EXPECT_EQ(hold.wall_contacts(), 1u);

    World release = adhesive(0.5 * m * g, Vec3(0, 0, g));
    release.run(20000);
    EXPECT_EQ(release.wall_contacts(), 0u);
    EXPECT_GT(release.particles.x[0].z(), r + 0.01);
}

TEST(adhesion, two_free_spheres_settle_at_force_over_stiffness) {
    World w;
    w.gravity = Vec3::Zero();
    w.dt = 2e-5;
    const double f0 = 0.01;
    w.set_particle_model(law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
                              {"adhesion", {{"force", num(f0)}}}}));
    // Released from rest at twice the equilibrium overlap: the damped spring
    // swings to no less than d = 0 and settles in between.
    w.particles.add(Vec3(-r + f0 / kn, 0, 0), Vec3::Zero(), r, rho, 0);
    w.particles.add(Vec3(r - f0 / kn, 0, 0), Vec3::Zero(), r, rho, 0);
    w.run(30000);
    const double d = 2 * r - (w.particles.x[1] - w.particles.x[0]).norm();
    EXPECT_NEAR(d, f0 / kn, 1e-3 * f0 / kn);
}

TEST(adhesion, limit_force_choice_decides_whether_an_adhesive_block_sticks) {
    // On an incline with tan(theta) = 0.45 > mu = 0.3 and F_0 = m g:
    // repulsive: cap mu (m g cos + F_0) = 0.57 m g > m g sin = 0.41 m g: sticks;
    // net:       cap mu m g cos = 0.27 m g < 0.41 m g: slides.
    const double m = sphere_mass(r, rho), theta = std::atan(0.45);
    const Vec3 gravity = g * Vec3(std::sin(theta), 0, -std::cos(theta));
    World stick = adhesive(m * g, gravity, LimitForce::repulsive);
    World slide = adhesive(m * g, gravity, LimitForce::net);
    stick.run(25000);
    slide.run(25000);
    EXPECT_LT(std::abs(stick.particles.v[0].x()), 1e-4);
    const double a = g * (std::sin(theta) - 0.3 * std::cos(theta));
    EXPECT_NEAR(slide.particles.v[0].x(), a * slide.time, 0.02 * a * slide.time);
}

// surface_adhesion (DMT pull-off, 2 pi w R*): one surface energy, a force that
// grows with the size. On a plane (R* = R) the equilibrium overlap is
// (m g + 2 pi w R) / K_n for two sizes (tolerance as above).
TEST(surface_adhesion, equilibrium_overlap_on_a_plane_grows_with_the_radius) {
    const double w_adh = 0.5;  // J/m^2
    for (double radius : {0.001, 0.004}) {
        World w =
            floor_world(law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
                             {"surface_adhesion", {{"surface_energy", num(w_adh)}}},
                             {"tangential_spring", {{"stiffness", num(kt)}, {"friction", "0.3"}}}}),
                        2e-6);
        const double m = sphere_mass(radius, rho), f = 2 * pi * w_adh * radius;
        w.particles.add(Vec3(0, 0, radius - f / kn), Vec3::Zero(), radius, rho, 0);
        w.run(radius < 0.002 ? 60000 : 200000);
        const double d = radius - w.particles.x[0].z();
        EXPECT_NEAR(d, (m * g + f) / kn, 1e-3 * (m * g + f) / kn) << "radius " << radius;
    }
}

TEST(surface_adhesion, two_free_spheres_settle_at_pi_w_r_over_stiffness) {
    // Equal spheres: R* = R/2, so F = pi w R.
    World w;
    w.gravity = Vec3::Zero();
    w.dt = 2e-5;
    const double w_adh = 0.5, f = pi * w_adh * r;
    w.set_particle_model(law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
                              {"surface_adhesion", {{"surface_energy", num(w_adh)}}}}));
    w.particles.add(Vec3(-r + f / kn, 0, 0), Vec3::Zero(), r, rho, 0);
    w.particles.add(Vec3(r - f / kn, 0, 0), Vec3::Zero(), r, rho, 0);
    w.run(30000);
    const double d = 2 * r - (w.particles.x[1] - w.particles.x[0]).norm();
    EXPECT_NEAR(d, f / kn, 1e-3 * f / kn);
}

// adhesion with build_time: F = F_0 min(1, t_rest / t_build) while the contact
// rests, from zero again once it slides. A heavy sphere (1e9 kg/m^3: a step
// moves it by less than 1e-15 m) on a plane, its force read after each step:
// the spring K_n d less the built-up force, to round-off (1e-9 of F_0).
TEST(adhesion, builds_up_over_the_rest_time_and_starts_again_after_sliding) {
    const double f0 = 0.01, t_build = 2e-4, dt = 1e-6, d = 1e-6;
    World w = floor_world(
        law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
             {"adhesion",
              {{"force", num(f0)}, {"build_time", num(t_build)}, {"rest_speed", "0.01"}}},
             {"tangential_spring", {{"stiffness", num(kt)}, {"friction", "0.3"}}}}),
        dt);
    w.gravity = Vec3::Zero();
    w.particles.add(Vec3(0, 0, 2 * r), Vec3::Zero(), r, 1e9, 0);
    w.step();  // apart: a world's first step computes its forces twice
    auto place = [&](const Vec3& v) {
        w.particles.x[0] = Vec3(0, 0, r - d);
        w.particles.v[0] = v;
        w.particles.omega[0] = Vec3::Zero();
        w.particles.force[0] = Vec3::Zero();
    };
    place(Vec3::Zero());
    for (int k = 1; k <= 300; ++k) {
        w.step();
        const double built = std::min(1.0, k * dt / t_build) * f0;
        ASSERT_NEAR(w.particles.force[0].z(), kn * d - built, 1e-9 * f0) << "step " << k;
        place(Vec3::Zero());
    }
    // Sliding at 2 cm/s (above the 1 cm/s of rest): no adhesion; at rest again, it builds anew.
    place(Vec3(0.02, 0, 0));
    w.step();
    EXPECT_NEAR(w.particles.force[0].z(), kn * d, 1e-9 * f0);
    place(Vec3::Zero());
    w.step();
    EXPECT_NEAR(w.particles.force[0].z(), kn * d - dt / t_build * f0, 1e-9 * f0);
}

TEST(adhesion, a_sphere_that_must_rest_first_is_not_caught_by_a_ceiling) {
    // Under a ceiling, pulled away by its weight m g < F_0 = 2 m g: with the
    // force at once it hangs; built up over 50 ms it falls before the force
    // holds it (at first it is F_0 dt / t_build, far below m g).
    const double m = sphere_mass(r, rho);
    auto hangs = [&](double t_build) {
        World w;
        w.dt = 2e-5;
        w.gravity = Vec3(0, 0, -g);
        w.set_particle_model(
            law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.3"}}},
                 {"adhesion", {{"force", num(2 * m * g)}, {"build_time", num(t_build)}}}}));
        w.add_wall(std::make_unique<PlaneWall>("ceiling", Vec3::Zero(), -Vec3::UnitZ()));
        w.particles.add(Vec3(0, 0, -r + m * g / kn), Vec3::Zero(), r, rho, 0);
        w.run(20000);
        return w.wall_contacts() == 1;
    };
    EXPECT_TRUE(hangs(0));
    EXPECT_FALSE(hangs(0.05));
}
