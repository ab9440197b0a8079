// Energy conservation with damping and friction off: an elastic gas of spheres
// in a closed box. Velocity Verlet is symplectic, so the total energy (kinetic +
// 1/2 K d^2 of every overlap) oscillates during contacts but does not drift. The
// bound 0.2% over 40,000 steps and ~ thousands of collisions is what dt = t_c/50
// gives for the entry and exit of a contact between steps (of order (dt/t_c)^2
// per collision, with random signs).
#include <gtest/gtest.h>

#include "core/insertion.hpp"
#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr double k = 2000;

double elastic_energy(const World& w) {
    const auto& p = w.particles;
    double e = 0;
    const auto& nb = w.neighbour_list();
    for (std::size_t q = 0; q < nb.pairs(); ++q) {
        const double d =
            p.radius[nb.i[q]] + p.radius[nb.j[q]] - (p.x[nb.i[q]] - p.x[nb.j[q]]).norm();
        if (d > 0) e += 0.5 * k * d * d;
    }
    const Vec3 lo(0, 0, 0), hi(0.05, 0.05, 0.05);
    for (std::size_t i = 0; i < p.size(); ++i)
        for (int a = 0; a < 3; ++a) {
            const double d1 = p.radius[i] - (p.x[i][a] - lo[a]),
                         d2 = p.radius[i] - (hi[a] - p.x[i][a]);
            if (d1 > 0) e += 0.5 * k * d1 * d1;
            if (d2 > 0) e += 0.5 * k * d2 * d2;
        }
    return e;
}

}  // namespace

TEST(energy_conservation, elastic_gas_in_a_box_does_not_drift) {
    World w;
    w.gravity = Vec3::Zero();
    w.set_particle_model(law({{"voigt_normal", {{"stiffness", num(k)}, {"restitution", "1"}}}}));
    add_box(w, Vec3::Zero(), Vec3(0.05, 0.05, 0.05), true);
    InsertionSpec spec;
    spec.region = InsertionRegion::make_box(Vec3::Zero(), Vec3(0.05, 0.05, 0.05));
    spec.sizes = {{0.002, 0.002, 0.5}, {0.0025, 0.0025, 0.5}};
    spec.count = 300;
    Insertion fill(spec);
    fill(w);
    ASSERT_EQ(w.particles.size(), 300u);
    Random rnd(7);
    for (auto& v : w.particles.v)
        v = Vec3(rnd.uniform(-1, 1), rnd.uniform(-1, 1), rnd.uniform(-1, 1));
    const double m_min = sphere_mass(0.002, 2500);
    w.dt = w.contact_time(m_min).seconds / 50;
    w.step();
    const double e0 = w.kinetic_energy() + elastic_energy(w);
    double worst = 0;
    std::size_t collisions = 0;
    for (int s = 0; s < 40000; ++s) {
        w.step();
        collisions += w.particle_contacts();
        if (s % 100 == 0)
            worst = std::max(worst, std::abs(w.kinetic_energy() + elastic_energy(w) - e0) / e0);
    }
    EXPECT_GT(collisions, 10000u);  // contact-steps: the gas did collide
    EXPECT_LT(worst, 2e-3);
}
