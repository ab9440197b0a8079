// Normal impact of two spheres and of a sphere on a plane against the Voigt
// analytic solution (Chung and Ooi 2011, tests 1-2, for the linear model):
//   e = exp(-eta/(2 m*) t_c),  t_c = pi / sqrt(K/m* - (eta/(2 m*))^2).
// The contact is detected at whole steps, so the measured duration can be off by
// up to one step at each end: tolerance 2 dt (dt = t_c/200, i.e. 1%). The
// restitution is measured from velocities after separation; entering and leaving
// mid-step costs an error of order (dt/t_c)^2 in energy, so 0.5% is a safe bound.
#include <gtest/gtest.h>

#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

struct Impact {
    double restitution;
    double duration;
};

double voigt_duration(double k, double m, double e) {
    const double l = std::log(e);
    const double eta = 2 * std::sqrt(m * k) * std::abs(l) / std::sqrt(pi * pi + l * l);
    return pi / std::sqrt(k / m - std::pow(eta / (2 * m), 2));
}

Impact two_spheres(double e, double k, double r, double v) {
    const double m = sphere_mass(r, 2500), m_eff = m / 2;
    World w;
    w.gravity = Vec3::Zero();
    w.dt = voigt_duration(k, m_eff, e) / 200;
    w.set_particle_model(law({{"voigt_normal", {{"stiffness", num(k)}, {"restitution", num(e)}}}}));
    w.particles.add(Vec3(-r - 0.0005, 0, 0), Vec3(v, 0, 0), r, 2500, 0);
    w.particles.add(Vec3(r + 0.0005, 0, 0), Vec3(-v, 0, 0), r, 2500, 0);
    int in_contact = 0;
    for (int s = 0; s < 20000; ++s) {
        w.step();
        in_contact += w.particle_contacts() > 0;
        const auto a = index_of(w, 0), b = index_of(w, 1);
        if (in_contact && w.particle_contacts() == 0) {
            const double rel = w.particles.v[b].x() - w.particles.v[a].x();
            return {rel / (2 * v), in_contact * w.dt};
        }
    }
    return {-1, -1};
}

Impact sphere_on_plane(double e, double k, double r, double v) {
    const double m = sphere_mass(r, 2500);
    World w = floor_world(law({{"voigt_normal", {{"stiffness", num(k)}, {"restitution", num(e)}}}}),
                          voigt_duration(k, m, e) / 200);
    w.gravity = Vec3::Zero();
    w.particles.add(Vec3(0, 0, r + 0.0005), Vec3(0, 0, -v), r, 2500, 0);
    int in_contact = 0;
    for (int s = 0; s < 20000; ++s) {
        w.step();
        in_contact += w.wall_contacts() > 0;
        if (in_contact && w.wall_contacts() == 0)
            return {w.particles.v[0].z() / v, in_contact * w.dt};
    }
    return {-1, -1};
}

}  // namespace

TEST(two_sphere_restitution, matches_voigt_analytic) {
    const double k = 2000, r = 0.004;
    for (double e : {0.3, 0.6, 0.9, 1.0}) {
        const Impact got = two_spheres(e, k, r, 0.5);
        const double t_c = voigt_duration(k, sphere_mass(r, 2500) / 2, e);
        EXPECT_NEAR(got.restitution, e, 0.005 * e) << "e = " << e;
        EXPECT_NEAR(got.duration, t_c, 2 * t_c / 200) << "e = " << e;
    }
}

TEST(sphere_on_plane_restitution, matches_voigt_analytic) {
    const double k = 1e5, r = 0.008;
    for (double e : {0.2, 0.5, 0.8, 1.0}) {
        const Impact got = sphere_on_plane(e, k, r, 1.0);
        const double t_c = voigt_duration(k, sphere_mass(r, 2500), e);
        EXPECT_NEAR(got.restitution, e, 0.005 * e) << "e = " << e;
        EXPECT_NEAR(got.duration, t_c, 2 * t_c / 200) << "e = " << e;
    }
}

TEST(sphere_on_plane_restitution, given_damping_equals_restitution_form) {
    // eta from e for m* = m must give the same rebound as that eta given directly.
    const double k = 1e5, r = 0.008, e = 0.5, m = sphere_mass(r, 2500);
    const double l = std::log(e);
    const double eta = 2 * std::sqrt(m * k) * std::abs(l) / std::sqrt(pi * pi + l * l);
    World w = floor_world(law({{"voigt_normal", {{"stiffness", "1e5"}, {"damping", num(eta)}}}}),
                          voigt_duration(k, m, e) / 200);
    w.gravity = Vec3::Zero();
    w.particles.add(Vec3(0, 0, r + 0.0005), Vec3(0, 0, -1), r, 2500, 0);
    bool touched = false;
    for (int s = 0; s < 20000 && !(touched && w.wall_contacts() == 0); ++s) {
        w.step();
        touched |= w.wall_contacts() > 0;
    }
    EXPECT_NEAR(w.particles.v[0].z(), e, 0.005 * e);
}
