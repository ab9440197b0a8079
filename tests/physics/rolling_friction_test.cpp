// Rolling friction, seed Eq. (5): a sphere rolling without slip on a plane under
// a constant torque M decelerates at a = 5 M / (7 m R) and stops after
// s = 7 m R v0^2 / (10 M). With lever R*: M = mu_r R m g, s = 7 v0^2/(10 mu_r g);
// with the contact radius b = sqrt(R d), d = m g / K_n. Tolerance 1%: the
// tangential spring's oscillation and the last step of the limiter shift the
// stopping point by microns on a path of centimetres.
#include <gtest/gtest.h>

#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr double r = 0.004, rho = 2500, kn = 2e4, kt = 1e4, g = 9.81, mu = 0.5;

World rolling_sphere(double mu_r, const char* lever, double v0, const char* at_rest = "spring") {
    World w =
        floor_world(law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.5"}}},
                         {"tangential_spring", {{"stiffness", num(kt)}, {"friction", num(mu)}}},
                         {"rolling_friction",
                          {{"coefficient", num(mu_r)}, {"lever", lever}, {"at_rest", at_rest}}}}),
                    2e-5);
    const double m = sphere_mass(r, rho);
    w.particles.add(Vec3(0, 0, r - m * g / kn), Vec3(v0, 0, 0), r, rho, 0);
    w.particles.omega[0] = Vec3(0, v0 / r, 0);
    return w;
}

double run_until_stopped(World& w) {
    for (int s = 0; s < 2000000 && w.particles.v[0].x() > 0; ++s) w.step();
    return w.particles.x[0].x();
}

}  // namespace

TEST(rolling_on_plane, stops_at_the_distance_of_a_constant_torque_particle_radius) {
    const double mu_r = 0.1, v0 = 0.3;
    World w = rolling_sphere(mu_r, "particle_radius", v0);
    const double s = 7 * v0 * v0 / (10 * mu_r * g);
    EXPECT_NEAR(run_until_stopped(w), s, 0.01 * s);
}

TEST(rolling_on_plane, without_the_spring_stops_at_the_same_distance) {
    // at_rest = "none" changes nothing while the sphere rolls.
    const double mu_r = 0.1, v0 = 0.3;
    World w = rolling_sphere(mu_r, "particle_radius", v0, "none");
    const double s = 7 * v0 * v0 / (10 * mu_r * g);
    EXPECT_NEAR(run_until_stopped(w), s, 0.01 * s);
}

TEST(rolling_on_plane, stops_at_the_distance_of_a_constant_torque_contact_radius) {
    const double mu_r = 4.0, v0 = 0.3;  // the seed's coefficient
    World w = rolling_sphere(mu_r, "contact_radius", v0);
    const double m = sphere_mass(r, rho), b = std::sqrt(r * m * g / kn);
    const double s = 7 * m * r * v0 * v0 / (10 * mu_r * b * m * g);
    EXPECT_NEAR(run_until_stopped(w), s, 0.01 * s);
}

TEST(rolling_on_plane, sphere_at_rest_neither_creeps_nor_oscillates) {
    World w = rolling_sphere(4.0, "contact_radius", 0.05);
    run_until_stopped(w);
    w.run(1000);  // let the last step of the limiter settle
    const Vec3 x0 = w.particles.x[0];
    double v_max = 0, w_max = 0;
    for (int s = 0; s < 50000; ++s) {  // one second
        w.step();
        v_max = std::max(v_max, w.particles.v[0].norm());
        w_max = std::max(w_max, w.particles.omega[0].norm());
    }
    // Creep bound: well under a micron per second, against 0.05 m/s of the roll.
    EXPECT_LT((w.particles.x[0] - x0).norm(), 1e-7);
    EXPECT_LT(v_max, 1e-5);
    EXPECT_LT(w_max * r, 1e-5);
}

// A sphere spinning in place on a frictionless plane feels the rolling torque
// alone: w falls linearly, M = mu_r R m g, and stops at t = w0 I / M. Each step
// removes dw = M dt / I; without the limiter the last step would overshoot by
// up to dw, so w must never go below zero (to round-off) and must stop within
// one step of the analytic time.
namespace {

struct Spin {
    double w_min = 1e9, t_zero = -1, t_stop = 0, dt = 0, w_end = 0;
    int history = 0;  // the law's history doubles per contact
};

Spin spin_on_plane(const char* at_rest) {
    const double mu_r = 0.5, w0 = 20.0, m = sphere_mass(r, rho), inertia = 0.4 * m * r * r;
    const auto l =
        law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.5"}}},
             {"tangential_spring", {{"stiffness", num(kt)}, {"friction", "0"}}},
             {"rolling_friction",
              {{"coefficient", num(mu_r)}, {"lever", "particle_radius"}, {"at_rest", at_rest}}}});
    World w = floor_world(l, 2e-5);
    w.particles.add(Vec3(0, 0, r - m * g / kn), Vec3::Zero(), r, rho, 0);
    w.particles.omega[0] = Vec3(0, w0, 0);
    Spin spin{
        .t_stop = w0 * inertia / (mu_r * r * m * g), .dt = w.dt, .history = l->history_size()};
    for (int s = 0; s < 40000; ++s) {
        w.step();
        spin.w_min = std::min(spin.w_min, w.particles.omega[0].y());
        if (spin.t_zero < 0 && w.particles.omega[0].y() <= 0) spin.t_zero = w.time;
    }
    spin.w_end = w.particles.omega[0].y();
    return spin;
}

}  // namespace

TEST(spinning_on_plane, constant_torque_never_reverses_the_rolling_velocity) {
    const Spin spin = spin_on_plane("spring");
    EXPECT_EQ(spin.history, 6);  // the tangential and the rolling spring
    EXPECT_GT(spin.w_min, -1e-12);
    EXPECT_NEAR(spin.t_zero, spin.t_stop, 1.5 * spin.dt);
}

// The same spin with at_rest = "none": the same linear fall, never reversed,
// and afterwards no rolling torque and no history (the law keeps none).
TEST(spinning_on_plane, without_the_spring_the_torque_stops_the_spin_and_then_vanishes) {
    const Spin spin = spin_on_plane("none");
    EXPECT_EQ(spin.history, 3);  // the tangential spring's only
    EXPECT_GT(spin.w_min, -1e-12);
    EXPECT_NEAR(spin.t_zero, spin.t_stop, 1.5 * spin.dt);
    EXPECT_LT(std::abs(spin.w_end), 1e-9);
}

// The branch of the law that the runs above rarely reach: a contact with no
// relative rotation (w = 0) whose rolling spring holds more than the cap,
// mu_r R* |f_n|, rolls at the cap in the direction of the spring's torque, and
// the spring is reset to hold it: M = -k_r phi m_max/|k_r phi|, phi' = -M/k_r.
// A spring under the cap keeps its torque and its history. Eleven contacts
// (a group of eight lanes and a tail of three), alternately over and under the
// cap; the effect's own arithmetic, so within 1e-12 relative.
TEST(rolling_friction, a_spring_over_the_cap_at_rest_rolls_at_the_cap_in_its_direction) {
    const double kn_wall = 2e4, mu_r = 0.2, ratio = 0.25, d = 1e-4, radius = 0.004;
    const auto rolling_law = law({{"voigt_normal", {{"stiffness", num(kn_wall)}, {"damping", "0"}}},
                                  {"rolling_friction",
                                   {{"coefficient", num(mu_r)},
                                    {"lever", "particle_radius"},
                                    {"stiffness_ratio", num(ratio)}}}});
    ASSERT_EQ(rolling_law->history_size(), 3);
    const int n = 11;
    auto b = wall_contact_batch(n, 3, d, radius);
    const double kr = ratio * kn_wall * radius * radius, m_max = mu_r * radius * kn_wall * d;
    for (int k = 0; k < n; ++k) {
        // The spring's torque at 3 (over) or 0.5 (under) times the cap, turned by k.
        const double scale = (k % 2 == 0 ? 3.0 : 0.5) * m_max / kr, angle = 0.7 * k;
        b->history[0][k] = scale * std::cos(angle);
        b->history[1][k] = scale * std::sin(angle);
        b->history[2][k] = 0;
    }
    const ContactBatch before = *b;
    b->clear_results();
    rolling_law->apply(*b, StepContext{1e-5});
    for (int k = 0; k < n; ++k) {
        const Vec3 phi(before.history[0][k], before.history[1][k], before.history[2][k]);
        const Vec3 spring = -kr * phi;
        const bool over = spring.norm() > m_max;
        const Vec3 m = over ? Vec3(spring * (m_max / spring.norm())) : spring;
        const Vec3 held = over ? Vec3(-m / kr) : phi;
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(b->torque_i.at(k)[c], m[c], 1e-12 * m_max) << "contact " << k;
            EXPECT_NEAR(b->torque_j.at(k)[c], -m[c], 1e-12 * m_max) << "contact " << k;
            EXPECT_NEAR(b->history[static_cast<std::size_t>(c)][k], held[c], 1e-12 * m_max / kr)
                << "contact " << k;
        }
    }
}

// The shape term mu_s R* of rolling_friction: with mu_r = 0 it is the
// particle_radius lever's torque, bit for bit; added to a particle-radius
// mu_r, the sphere stops where mu_r + mu_s alone stops it (the analytic
// distance, as above).
TEST(rolling_on_plane, shape_term_is_a_particle_radius_lever) {
    const double v0 = 0.3, mu_s = 0.1;
    auto sphere = [&](double mu_r, const char* lever, double shape) {
        World w =
            floor_world(law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.5"}}},
                             {"tangential_spring", {{"stiffness", num(kt)}, {"friction", num(mu)}}},
                             {"rolling_friction",
                              {{"coefficient", num(mu_r)},
                               {"lever", lever},
                               {"shape_coefficient", num(shape)}}}}),
                        2e-5);
        const double m = sphere_mass(r, rho);
        w.particles.add(Vec3(0, 0, r - m * g / kn), Vec3(v0, 0, 0), r, rho, 0);
        w.particles.omega[0] = Vec3(0, v0 / r, 0);
        return w;
    };
    World shape = sphere(0, "contact_radius", mu_s), lever = sphere(mu_s, "particle_radius", 0);
    const double stop_shape = run_until_stopped(shape), stop_lever = run_until_stopped(lever);
    EXPECT_EQ(stop_shape, stop_lever);
    World both = sphere(0.05, "particle_radius", 0.05);
    const double s = 7 * v0 * v0 / (10 * 0.1 * g);
    EXPECT_NEAR(run_until_stopped(both), s, 0.01 * s);
    EXPECT_NEAR(stop_shape, s, 0.01 * s);
}
