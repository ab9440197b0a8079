// The bed gauge: the events' counting test against the quantile itself.
#include "core/bed_height.hpp"

#include <gtest/gtest.h>

#include <random>

#include "../physics/test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

// bed_height_reaches(w, g, H) must be bed_height(w, g) >= H for every H: at
// each seen top exactly (where >= and > part), just below and above it, and
// for gauges with a box, a speed limit, one to three ignored columns and several quantiles,
// on 1, 2 and 3 threads (each counts its own range of the particles). It fails
// if the count is off by one at the quantile's index or the boundary, or if a
// thread's range is left out of the sum.
TEST(bed_height, the_event_count_agrees_with_the_quantile_at_every_height) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> across(-0.1, 0.1), up(0, 0.3), speed(0, 0.1),
        radius(0.002, 0.005);
    int decided = 0, reached = 0;
    for (int trial = 0; trial < 40; ++trial) {
        World w;
        w.set_particle_model(seed_law());
        w.threads = 1 + trial % 3;
        w.min_particles_per_thread = 1;
        const int n = 1 + trial * 7;
        for (int i = 0; i < n; ++i)
            w.particles.add(Vec3(across(rng), across(rng), up(rng)), Vec3(0, 0, speed(rng)),
                            radius(rng), 2500, 0);
        BedGauge g;
        g.quantile = std::array{0.5, 0.9, 0.99, 0.995, 1.0}[trial % 5];
        if (trial % 2) {
            g.lo = Vec3(-0.08, -0.08, 0);
            g.hi = Vec3(0.08, 0.08, 0.25);
            g.max_speed = 0.07;
            // One to three ignored columns (the count takes its own loop for each).
            for (int k = 0; k <= trial / 2 % 3; ++k)
                g.ignore.push_back(
                    {Vec3(-0.02 + 0.05 * k, -0.02, -1), Vec3(0.02 + 0.05 * k, 0.02, 1)});
        }
        const double h = bed_height(w, g);
        std::vector<double> heights{
            0.0, -1.0, 1.0, h, std::nextafter(h, 1.0), std::nextafter(h, -1.0)};
        for (std::size_t i = 0; i < w.particles.size(); ++i)
            heights.push_back(w.particles.x[i].z() + w.particles.radius[i]);
        for (const double at : heights) {
            EXPECT_EQ(bed_height_reaches(w, g, at), h >= at)
                << "trial " << trial << ", " << n << " spheres, quantile " << g.quantile
                << ", height " << at << " against the gauge's " << h;
            ++decided;
            reached += h >= at;
        }
    }
    // Both answers occur often.
    EXPECT_GT(reached, 300);
    EXPECT_GT(decided - reached, 300);
}
