// The Verlet list holds every pair within the skin, each once, and is rebuilt
// only when a particle has moved more than half the skin; history survives the
// re-sort at each rebuild.
#include "core/neighbour_list.hpp"

#include <gtest/gtest.h>

#include <set>

#include "../physics/test_world.hpp"
#include "core/insertion.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

TEST(neighbour_list, matches_brute_force_with_skin) {
    World w;
    w.gravity = Vec3::Zero();
    w.skin = 0.002;
    w.set_particle_model(seed_law());
    InsertionSpec spec;
    spec.region = InsertionRegion::make_box(Vec3::Zero(), Vec3(0.1, 0.1, 0.05));
    spec.sizes = {{0.002, 0.002, 0.5}, {0.004, 0.004, 0.5}};
    spec.count = 450;
    Insertion fill(spec);
    fill(w);
    ASSERT_EQ(w.particles.size(), 450u);
    w.step();  // builds the list (and re-sorts)
    const auto& p = w.particles;
    std::set<std::pair<std::uint32_t, std::uint32_t>> expected, got;
    for (std::uint32_t a = 0; a < p.size(); ++a)
        for (std::uint32_t b = a + 1; b < p.size(); ++b)
            if ((p.x[a] - p.x[b]).norm() < p.radius[a] + p.radius[b] + w.skin - 1e-9)
                expected.insert(
                    {std::min(p.cold.id[a], p.cold.id[b]), std::max(p.cold.id[a], p.cold.id[b])});
    const auto& nb = w.neighbour_list();
    for (std::size_t q = 0; q < nb.pairs(); ++q) {
        auto a = p.cold.id[nb.i[q]], b = p.cold.id[nb.j[q]];
        auto key = std::make_pair(std::min(a, b), std::max(a, b));
        EXPECT_TRUE(got.insert(key).second) << "pair listed twice";
    }
    // Particles moved by one step since the build; the skin covers that.
    for (const auto& e : expected) EXPECT_TRUE(got.count(e)) << e.first << "-" << e.second;
    EXPECT_GT(expected.size(), 80u);
}

TEST(neighbour_list, cells_stay_small_over_a_wide_sparse_domain) {
    // A dense block of particles plus a few spread over a floor 100 times wider
    // (a heap spilling onto the floor): the cells stay as wide as the reach, and
    // the list still matches brute force.
    std::vector<Vec3> spread;
    for (int k = 0; k < 40; ++k)
        spread.emplace_back(-1.0 + 0.05 * k, 0.5 + 0.05 * k, 0.002 * (k % 3));
    const CellGrid wide = make_grid(spread, 0.01);
    EXPECT_EQ(wide.cell, 0.01);
    EXPECT_GE(wide.nx, 195);

    World w;
    w.gravity = Vec3::Zero();
    w.skin = 0.001;
    w.set_particle_model(seed_law());
    // A 6 x 6 x 6 lattice 4.5 mm apart: neighbours along the axes are 0.5 mm
    // apart (listed), diagonal ones 2.4 mm (not).
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
            for (int k = 0; k < 6; ++k)
                w.particles.add(Vec3(0.0045 * i, 0.0045 * j, 0.0045 * k), Vec3::Zero(), 0.002, 2500,
                                0);
    for (const auto& x : spread) w.particles.add(x, Vec3::Zero(), 0.002, 2500, 0);
    w.particles.add(Vec3(0.6, 0.2, 0), Vec3::Zero(), 0.002, 2500, 0);  // a pair far out
    w.particles.add(Vec3(0.6045, 0.2, 0), Vec3::Zero(), 0.002, 2500, 0);
    w.step();
    const auto& p = w.particles;
    std::size_t expected = 0;
    for (std::uint32_t a = 0; a < p.size(); ++a)
        for (std::uint32_t b = a + 1; b < p.size(); ++b)
            expected += (p.x[a] - p.x[b]).norm() < p.radius[a] + p.radius[b] + w.skin - 1e-9;
    std::set<std::pair<std::uint32_t, std::uint32_t>> got;
    const auto& nb = w.neighbour_list();
    for (std::size_t q = 0; q < nb.pairs(); ++q) {
        const double reach = p.radius[nb.i[q]] + p.radius[nb.j[q]] + w.skin;
        if ((p.x[nb.i[q]] - p.x[nb.j[q]]).norm() < reach - 1e-9) got.insert({nb.i[q], nb.j[q]});
    }
    EXPECT_EQ(got.size(), expected);
    EXPECT_EQ(expected, 3u * 6 * 6 * 5 + 1);  // the lattice's axis pairs and the far pair
}

TEST(neighbour_list, rebuilds_only_after_half_the_skin) {
    World w;
    w.gravity = Vec3::Zero();
    w.dt = 1e-4;
    w.skin = 0.001;
    w.set_particle_model(seed_law());
    w.particles.add(Vec3(0, 0, 0), Vec3(0.1, 0, 0), 0.004, 2500, 0);  // 10 um per step
    w.particles.add(Vec3(0.05, 0, 0), Vec3::Zero(), 0.004, 2500, 0);
    w.run(1000);  // 10 mm: a rebuild every 0.5 mm, i.e. every 50 steps
    EXPECT_GE(w.rebuilds(), 19u);
    EXPECT_LE(w.rebuilds(), 22u);
}

TEST(neighbour_list, morton_order_keeps_neighbours_close_in_memory) {
    std::vector<Vec3> x;
    for (int i = 0; i < 16; ++i)
        for (int j = 0; j < 16; ++j)
            for (int k = 0; k < 16; ++k) x.emplace_back((k * 7 % 16) * 0.01, j * 0.01, i * 0.01);
    const CellGrid g = make_grid(x, 0.01);
    const auto order = morton_order(x, g);
    double jump_sorted = 0, jump_raw = 0;
    for (std::size_t k = 1; k < x.size(); ++k) {
        jump_sorted += (x[order[k]] - x[order[k - 1]]).norm();
        jump_raw += (x[k] - x[k - 1]).norm();
    }
    EXPECT_LT(jump_sorted, 0.5 * jump_raw);
}

TEST(contact_history, tangential_spring_survives_rebuild_and_resort) {
    // A sphere pressed on another and dragged slowly sideways: the tangential
    // force builds up smoothly; a rebuild (with re-sort, ids reversed in order)
    // in the middle must not reset it.
    World w;
    w.gravity = Vec3::Zero();
    w.dt = 1e-5;
    w.skin = 2e-6;  // a rebuild every few steps
    w.set_particle_model(law({{"voigt_normal", {{"stiffness", "2000"}, {"damping", "0"}}},
                              {"tangential_spring", {{"stiffness", "1000"}, {"friction", "10"}}}}));
    const double r = 0.004;
    w.particles.add(Vec3(0.1, 0, 0), Vec3(0, 0, 0), r, 1e9, 0);  // heavy: barely moves
    w.particles.add(Vec3(0.1, 0, 2 * r - 1e-4), Vec3(0.01, 0, 0), r, 1e9, 0);
    double previous = 0;
    for (int s = 0; s < 200; ++s) {
        w.step();
        // The tangential part of the force on the dragged sphere.
        const std::size_t a = index_of(w, 0), b = index_of(w, 1);
        const Vec3 n = (w.particles.x[b] - w.particles.x[a]).normalized();
        const Vec3 fb = w.particles.force[b];
        const double f = (fb - fb.dot(n) * n).norm();
        EXPECT_GT(f, previous) << "step " << s;
        previous = f;
    }
    EXPECT_GT(w.rebuilds(), 10u);
    // Spring force K_t v t after 200 steps, to 1% (the dragged sphere slows a little).
    EXPECT_NEAR(previous, 1000 * 0.01 * 200 * 1e-5, 0.01 * 1000 * 0.01 * 200 * 1e-5);
}
