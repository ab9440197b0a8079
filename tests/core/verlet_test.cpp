// The drift and its measures (verlet.hpp): x moves by dt v, and the largest
// squared distance from the reference (and speed), each times inv_margin2
// when given, is found wherever it lies: in any lane of the groups of
// particles the loop keeps its running maxima in, or in the tail after them.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/verlet.hpp"

using namespace sinterdem;

namespace {

struct Expected {
    double worst = 0, fastest = 0;
};

// 21 particles (two groups of eight and a tail of five) at random, their
// references at random, and the largest distance and speed at particle `at`.
void fill(Particles& p, std::vector<Vec3>& reference, std::vector<double>& inv_margin2, int at,
          std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1, 1), scale(0.5, 2);
    for (int i = 0; i < 21; ++i) {
        const double big = i == at ? 10.0 : 1.0;
        const Vec3 x(u(rng), u(rng), u(rng)), v(u(rng), u(rng), u(rng));
        p.add(x, big * v, 0.004, 2500, 0.0);
        reference.push_back(p.x.back() + big * Vec3(u(rng), u(rng), u(rng)));
        inv_margin2.push_back(scale(rng));
    }
}

// From the places after the drift (the rounding of x + dt v is not at issue here).
Expected by_hand(const Particles& p, const std::vector<Vec3>& reference,
                 const std::vector<double>* inv_margin2) {
    Expected e;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double s = inv_margin2 ? (*inv_margin2)[i] : 1.0;
        e.worst = std::max(e.worst, (p.x[i] - reference[i]).squaredNorm() * s);
        e.fastest = std::max(e.fastest, p.v[i].squaredNorm() * s);
    }
    return e;
}

}  // namespace

TEST(drift, finds_the_largest_distance_and_speed_in_every_lane_and_the_tail) {
    std::mt19937_64 rng(9);
    const double dt = 0.01;
    for (int at = 0; at < 21; ++at)
        for (const bool scaled : {false, true}) {
            Particles p;
            std::vector<Vec3> reference;
            std::vector<double> inv_margin2;
            fill(p, reference, inv_margin2, at, rng);
            const std::vector<Vec3> before = p.x;
            double speed2 = 0;
            const double worst = drift(p, 0, p.size(), dt, &reference,
                                       scaled ? inv_margin2.data() : nullptr, &speed2);
            const Expected e = by_hand(p, reference, scaled ? &inv_margin2 : nullptr);
            // Within a few ulps: the compiler may fuse the sums of squares differently.
            EXPECT_DOUBLE_EQ(worst, e.worst) << "largest at " << at;
            EXPECT_DOUBLE_EQ(speed2, e.fastest) << "largest at " << at;
            for (std::size_t i = 0; i < p.size(); ++i)
                EXPECT_LT((p.x[i] - before[i] - dt * p.v[i]).norm(), 1e-15);
        }
}

TEST(drift, a_particle_that_is_not_finite_makes_the_distance_infinite) {
    std::mt19937_64 rng(4);
    for (const int at : {3, 12, 18}) {
        Particles p;
        std::vector<Vec3> reference;
        std::vector<double> inv_margin2;
        fill(p, reference, inv_margin2, -1, rng);
        p.v[static_cast<std::size_t>(at)].y() = std::nan("");
        double speed2 = 0;
        EXPECT_EQ(drift(p, 0, p.size(), 0.01, &reference, nullptr, &speed2), HUGE_VAL) << at;
        EXPECT_EQ(speed2, HUGE_VAL) << at;
    }
}

// Each particle's velocity and spin take its own h/m and h/I times its own force
// and torque, for every lane of a group of eight and the tail after them (the
// AVX-512 path spreads each particle's factor over its x, y and z): the same
// bits as the scalar formula, which is what the loops compute with no contraction.
TEST(half_kick, gives_each_particle_its_own_mass_and_inertia_in_every_lane_and_the_tail) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-1, 1), radius(0.002, 0.01), density(1000, 5000);
    for (const std::size_t begin : {0u, 3u}) {
        Particles p;
        for (int i = 0; i < 21; ++i) {
            p.add(Vec3(u(rng), u(rng), u(rng)), Vec3(u(rng), u(rng), u(rng)), radius(rng),
                  density(rng), 0.0);
            p.omega.back() = Vec3(u(rng), u(rng), u(rng));
            p.force.back() = Vec3(u(rng), u(rng), u(rng));
            p.torque.back() = 1e-6 * Vec3(u(rng), u(rng), u(rng));
        }
        const std::vector<Vec3> v0 = p.v, w0 = p.omega;
        const double h = 1e-5;
        half_kick(p, begin, p.size(), h);
        for (std::size_t i = 0; i < p.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                const bool kicked = i >= begin;
                const double a = h * p.inv_mass[i], b = h * p.inv_inertia[i];
                EXPECT_EQ(p.v[i][c], kicked ? v0[i][c] + a * p.force[i][c] : v0[i][c])
                    << "particle " << i << " component " << c;
                EXPECT_EQ(p.omega[i][c], kicked ? w0[i][c] + b * p.torque[i][c] : w0[i][c])
                    << "particle " << i << " component " << c;
            }
    }
}
