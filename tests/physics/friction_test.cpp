// Coulomb friction on a plane and an incline, and oblique impact
// (Chung and Ooi 2011, tests 5-6; the sliding-to-rolling transition of a sphere).
// The sphere starts at its static overlap d = m g/K_n so that no normal bounce
// disturbs the tangential motion. Tolerances: the tangential spring lets the
// contact point oscillate by about mu m g/K_t, which shifts velocities by far less
// than 1% over the runs below; 1% is used for kinematics, 0.5% for impulse ratios.
#include <gtest/gtest.h>

#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr double r = 0.004, rho = 2500, kn = 2e4, kt = 1e4, g = 9.81;

std::vector<EffectConfig> frictional(double mu, double mu_r = 0,
                                     const char* lever = "contact_radius") {
    std::vector<EffectConfig> e = {
        {"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.5"}}},
        {"tangential_spring", {{"stiffness", num(kt)}, {"friction", num(mu)}}}};
    if (mu_r > 0) e.push_back({"rolling_friction", {{"coefficient", num(mu_r)}, {"lever", lever}}});
    return e;
}

// A sphere resting on the floor at its static overlap, gravity tilted by theta
// about y (equivalent to an incline of angle theta).
World on_floor(const std::vector<EffectConfig>& effects, double theta, const Vec3& v0,
               const Vec3& w0) {
    World w = floor_world(law(effects), 2e-5);
    w.gravity = g * Vec3(std::sin(theta), 0, -std::cos(theta));
    const double m = sphere_mass(r, rho);
    w.particles.add(Vec3(0, 0, r - m * g * std::cos(theta) / kn), v0, r, rho, 0);
    w.particles.omega[0] = w0;
    return w;
}

}  // namespace

TEST(sliding_on_plane, coulomb_deceleration_then_rolling_at_five_sevenths) {
    const double mu = 0.3, v0 = 1.0;
    World w = on_floor(frictional(mu), 0, Vec3(v0, 0, 0), Vec3::Zero());
    const double t_roll = 2 * v0 / (7 * mu * g);
    w.run(static_cast<std::uint64_t>(0.5 * t_roll / w.dt));
    EXPECT_NEAR(w.particles.v[0].x(), v0 - mu * g * w.time, 0.01 * v0);
    w.run(static_cast<std::uint64_t>(t_roll / w.dt));
    EXPECT_NEAR(w.particles.v[0].x(), 5.0 / 7.0 * v0, 0.005 * v0);
    // Rolling without slip: the contact point is at rest.
    EXPECT_NEAR(w.particles.omega[0].y() * r, w.particles.v[0].x(), 0.005 * v0);
}

TEST(block_on_incline, rolls_without_slip_below_the_slip_angle) {
    const double mu = 0.3, theta = std::atan(0.5 * 3.5 * mu);  // tan(theta) < 7 mu / 2
    World w = on_floor(frictional(mu), theta, Vec3::Zero(), Vec3::Zero());
    w.run(20000);
    EXPECT_NEAR(w.particles.v[0].x(), 5.0 / 7.0 * g * std::sin(theta) * w.time,
                0.01 * g * std::sin(theta) * w.time);
}

TEST(block_on_incline, slides_above_the_slip_angle) {
    const double mu = 0.2, theta = std::atan(2 * 3.5 * mu);  // tan(theta) > 7 mu / 2
    World w = on_floor(frictional(mu), theta, Vec3::Zero(), Vec3::Zero());
    w.run(20000);
    const double a = g * (std::sin(theta) - mu * std::cos(theta));
    EXPECT_NEAR(w.particles.v[0].x(), a * w.time, 0.01 * a * w.time);
}

TEST(block_on_incline, sticks_below_the_friction_angle_when_rolling_is_blocked) {
    // mu_r = 4 with lever R resists any rolling (tan(theta) < mu_r), so the
    // sphere is a block: it sticks for tan(theta) < mu and slides above.
    const double mu = 0.5;
    World stick = on_floor(frictional(mu, 4.0, "particle_radius"), std::atan(0.9 * mu),
                           Vec3::Zero(), Vec3::Zero());
    stick.run(12500);
    const double x_half = stick.particles.x[0].x();
    stick.run(12500);
    // Elastic give of the contact point: tangential spring F_t/K_t plus the
    // rolling spring R (R F_t / k_r), k_r = 0.25 K_n R^2. The sudden load
    // overshoots the friction cap for a moment (undamped springs swing to twice
    // the static force) and slips a few times that give before it sticks. No
    // creep afterwards: nothing moves between half and full time.
    const double ft = sphere_mass(r, rho) * g * std::sin(std::atan(0.9 * mu));
    const double give = ft / kt + 4 * ft / kn;
    EXPECT_LT(std::abs(stick.particles.x[0].x()), 10 * give);
    EXPECT_LT(std::abs(stick.particles.x[0].x() - x_half), 1e-3 * give);
    EXPECT_LT(stick.particles.v[0].norm(), 1e-6);

    const double theta = std::atan(1.2 * mu);
    World slide =
        on_floor(frictional(mu, 4.0, "particle_radius"), theta, Vec3::Zero(), Vec3::Zero());
    slide.run(25000);
    const double a = g * (std::sin(theta) - mu * std::cos(theta));
    EXPECT_NEAR(slide.particles.v[0].x(), a * slide.time, 0.01 * a * slide.time);
    EXPECT_LT(std::abs(slide.particles.omega[0].y()), 1e-3 * slide.particles.v[0].x() / r);
}

TEST(oblique_impact, gross_sliding_rebound_and_spin) {
    // Sliding throughout the contact (v_t > 7/2 mu (1+e) v_n): the tangential
    // impulse is mu times the normal one, J_t = mu (1+e) m v_n. The spin is
    // J_t times the lever r - d over I: stiff contacts keep the overlap d below
    // 0.2% of r, which is added to the tolerance on the spin.
    const double mu = 0.1, vn = 1.0, vt = 3.0, e = 1.0, k = 1e7;
    World w = floor_world(
        law({{"voigt_normal", {{"stiffness", num(k)}, {"restitution", num(e)}}},
             {"tangential_spring", {{"stiffness", num(k / 2)}, {"friction", num(mu)}}}}),
        2e-7);
    w.gravity = Vec3::Zero();
    w.particles.add(Vec3(0, 0, r + 1e-4), Vec3(vt, 0, -vn), r, rho, 0);
    bool touched = false;
    for (int s = 0; s < 100000 && !(touched && w.wall_contacts() == 0); ++s) {
        w.step();
        touched |= w.wall_contacts() > 0;
    }
    const double jt = mu * (1 + e) * vn;
    EXPECT_NEAR(w.particles.v[0].z(), e * vn, 0.005 * vn);
    EXPECT_NEAR(w.particles.v[0].x(), vt - jt, 0.005 * jt);
    const double d_max = vn * std::sqrt(sphere_mass(r, rho) / k);
    EXPECT_NEAR(w.particles.omega[0].y(), 2.5 * jt / r, (0.005 + d_max / r) * 2.5 * jt / r);
}
