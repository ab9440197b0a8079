// The Verlet list holds every pair within the skin, each once, and is rebuilt
// only when a particle has moved more than half the skin; history survives the
// re-sort at each rebuild.
#include "core/neighbour_list.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <random>
#include <set>
#include <string>

#include "../physics/test_world.hpp"
#include "core/insertion.hpp"
#include "core/particles.hpp"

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

namespace {

// Every pair within the sum of its margins, as (i, j) with i < j, by brute force.
std::set<std::pair<std::uint32_t, std::uint32_t>> pairs_within_margins(
    const Particles& p, const std::vector<double>& margin) {
    std::set<std::pair<std::uint32_t, std::uint32_t>> out;
    for (std::uint32_t a = 0; a < p.size(); ++a)
        for (std::uint32_t b = a + 1; b < p.size(); ++b) {
            const double reach = p.radius[a] + p.radius[b] + margin[a] + margin[b];
            if ((p.x[a] - p.x[b]).squaredNorm() < reach * reach) out.insert({a, b});
        }
    return out;
}

// The first touching pair of w that its list lacks, as "a-b" (empty if none);
// counts the touching pairs into *touching.
std::string unlisted_touching_pair(const World& w, std::size_t* touching = nullptr) {
    const auto& p = w.particles;
    std::set<std::pair<std::uint32_t, std::uint32_t>> listed;
    const auto& nb = w.neighbour_list();
    for (std::size_t q = 0; q < nb.pairs(); ++q) listed.insert({nb.i[q], nb.j[q]});
    for (std::uint32_t a = 0; a < p.size(); ++a)
        for (std::uint32_t b = a + 1; b < p.size(); ++b) {
            if (!((p.x[a] - p.x[b]).norm() < p.radius[a] + p.radius[b])) continue;
            if (touching) ++*touching;
            if (!listed.count({a, b})) return std::to_string(a) + "-" + std::to_string(b);
        }
    return "";
}

}  // namespace

TEST(neighbour_list, margins_by_particle_match_brute_force) {
    // A dense block with a few wide particles (margins up to four times skin / 2)
    // among and around it: the list holds exactly the pairs within the sum of
    // their margins, each once in the row of its lower index, rows sorted, in
    // cell order and out of it, on one thread and on three.
    const double skin = 0.002, base = 0.5 * skin;
    Particles p;
    std::uint64_t state = 12345;
    auto uniform = [&] {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(state >> 11) / 9007199254740992.0;
    };
    for (int k = 0; k < 600; ++k)
        p.add(Vec3(0.06 * uniform(), 0.06 * uniform(), 0.03 * uniform()), Vec3::Zero(),
              0.002 + 0.002 * uniform(), 2500, 0);
    std::vector<double> margin(p.size(), base);
    for (std::size_t a = 0; a < p.size(); a += 17) margin[a] = base * (1 + 3 * uniform());
    double r_max = 0;
    for (double r : p.radius) r_max = std::max(r_max, r);
    const CellGrid grid = make_grid(p.x, 2 * r_max + skin);
    const auto expected_unsorted = pairs_within_margins(p, margin);
    // The same particles in cell order (the order a world's rebuild leaves).
    Particles sorted = p;
    const auto order = cell_order(sorted.x, grid);
    sorted.permute(order);
    std::vector<double> sorted_margin(p.size());
    for (std::size_t k = 0; k < order.size(); ++k) sorted_margin[k] = margin[order[k]];
    for (const bool in_order : {false, true})
        for (const int threads : {1, 3}) {
            const Particles& q = in_order ? sorted : p;
            const auto& m = in_order ? sorted_margin : margin;
            NeighbourList list;
            list.build(q, grid, skin, threads, static_cast<std::size_t>(-1), m);
            std::set<std::pair<std::uint32_t, std::uint32_t>> got;
            for (std::size_t a = 0; a < q.size(); ++a)
                for (std::uint32_t s = list.row[a]; s < list.row[a + 1]; ++s) {
                    EXPECT_EQ(list.i[s], a);
                    EXPECT_GT(list.j[s], a);
                    if (s > list.row[a]) {
                        EXPECT_LT(list.j[s - 1], list.j[s]) << "row not sorted";
                    }
                    EXPECT_TRUE(got.insert({list.i[s], list.j[s]}).second) << "listed twice";
                }
            const auto expected = in_order ? pairs_within_margins(q, m) : expected_unsorted;
            EXPECT_EQ(got, expected) << "in cell order " << in_order << ", threads " << threads;
        }
    EXPECT_GT(expected_unsorted.size(), 1000u);
    // The wide particles add pairs beyond the skin: the test covers them.
    EXPECT_GT(expected_unsorted.size(),
              pairs_within_margins(p, std::vector<double>(p.size(), base)).size());
}

TEST(neighbour_list, margins_by_speed_rebuild_less_for_the_same_collision) {
    // A sphere at 1 m/s hits one at rest. Its margin grows with its speed, so
    // the list lasts longer; the collision is the same to the bit (one pair:
    // the sums do not depend on the particles' order).
    struct Outcome {
        std::array<Vec3, 2> x, v;  // by id
        std::uint64_t rebuilds;
    };
    auto run = [](double lookahead) {
        World w;
        w.gravity = Vec3::Zero();
        w.dt = 1e-5;
        w.skin = 0.0004;
        w.skin_lookahead = lookahead;
        w.skin_max = 0.004;
        w.set_particle_model(seed_law());
        w.particles.add(Vec3(0, 0, 0), Vec3(1, 0, 0), 0.004, 2500, 0);
        w.particles.add(Vec3(0.0213, 0.001, 0), Vec3::Zero(), 0.004, 2500, 0);
        w.run(2000);  // 13.3 mm to the contact, the collision, and away
        Outcome o{{}, {}, w.rebuilds()};
        for (std::size_t a = 0; a < 2; ++a) {
            o.x[w.particles.cold.id[a]] = w.particles.x[a];
            o.v[w.particles.cold.id[a]] = w.particles.v[a];
        }
        return o;
    };
    const Outcome plain = run(0), fast = run(0.002);
    // 2 mm per list (speed 1 m/s times 2 ms) against 0.2 mm: at least 5 times fewer.
    EXPECT_LT(5 * fast.rebuilds, plain.rebuilds);
    // The partner was hit, and both move by the same bits in both runs.
    EXPECT_GT(plain.v[1].x(), 0.3);
    EXPECT_EQ(plain.v, fast.v);
    EXPECT_EQ(plain.x, fast.x);
}

TEST(neighbour_list, margins_by_speed_miss_no_contact_in_a_stream) {
    // Spheres poured fast onto a floor of resting ones: at every step every
    // touching pair is in the list, though the fast ones rebuild it rarely.
    World w;
    w.gravity = Vec3(0, 0, -9.81);
    w.dt = 2e-5;
    w.skin = 0.0005;
    w.skin_lookahead = 0.003;
    w.set_particle_model(seed_law());
    for (int i = 0; i < 8; ++i)
        for (int j = 0; j < 8; ++j) {
            w.particles.add(Vec3(0.008 * i, 0.008 * j, 0), Vec3::Zero(), 0.004, 2500, 0);
            w.particles.add(Vec3(0.008 * i + 0.002 * (j % 2), 0.008 * j, 0.012 + 0.002 * i),
                            Vec3(0.1 * (i % 3), 0, -2.0), 0.004, 2500, 0);
        }
    std::size_t touching = 0;
    for (int s = 0; s < 600; ++s) {
        w.step();
        ASSERT_EQ(unlisted_touching_pair(w, &touching), "") << "step " << s;
    }
    EXPECT_GT(touching, 5000u);  // the stream did hit the floor
}

TEST(neighbour_list, inserted_particles_join_the_lists_without_a_rebuild) {
    // A resting layer on a floor. Every 40 steps two spheres appear: one 0.2 mm
    // above a sphere of the layer (within the skin: a pair at once), one 0.2 mm
    // above the floor beside it (a wall candidate at once). The lists take them
    // without a rebuild; at every step every touching pair is listed, and the
    // new spheres land on the layer and on the floor.
    for (const double lookahead : {0.0, 0.003}) {
        const double r = 0.004;
        World w = floor_world(seed_law(), 2e-5);
        w.skin = 0.0005;
        w.skin_lookahead = lookahead;
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j)
                w.particles.add(Vec3(0.0081 * i, 0.0081 * j, r), Vec3::Zero(), r, 2500, 0);
        int events = 0;
        w.insert_delete_stage.push_back([&](World& world) {
            if (world.steps == 0 || world.steps % 40 != 0 || events == 5) return;
            const std::size_t under = index_of(world, static_cast<std::uint32_t>(7 * events));
            world.particles.add(world.particles.x[under] + Vec3(0, 0, 2 * r + 0.0002), Vec3::Zero(),
                                r, 2500, 0);
            world.particles.add(Vec3(0.1 + 0.02 * events, 0, r + 0.0002), Vec3::Zero(), r, 2500, 0);
            ++events;
        });
        std::uint64_t rebuilds_at_insertions = 0;
        for (int s = 0; s < 1200; ++s) {
            const std::uint64_t before = w.rebuilds();
            const std::size_t n = w.particles.size();
            w.step();
            if (w.particles.size() != n) rebuilds_at_insertions += w.rebuilds() - before;
            ASSERT_EQ(unlisted_touching_pair(w), "") << "step " << s;
            const auto& p = w.particles;
            // And every sphere that dips into the floor feels it (a force that may
            // pull at the end of a rebound: the dashpot is not clipped).
            for (std::size_t a = 0; a < p.size(); ++a)
                if (p.x[a].z() < p.radius[a]) {
                    ASSERT_GT(w.wall_force(a).norm(), 0) << "step " << s << ": id " << p.cold.id[a];
                }
        }
        EXPECT_EQ(events, 5);
        EXPECT_EQ(w.list_appends(), 5u) << "lookahead " << lookahead;
        EXPECT_EQ(rebuilds_at_insertions, 0u) << "lookahead " << lookahead;
        // Every new sphere rests: those on the layer at about 3 r, those on the floor at r.
        for (std::uint32_t id = 36; id < 46; ++id) {
            const std::size_t a = index_of(w, id);
            const double z = w.particles.x[a].z(), expected = id % 2 == 0 ? 3 * r : r;
            EXPECT_NEAR(z, expected, 0.05 * r) << "id " << id;
            EXPECT_LT(w.particles.v[a].norm(), 0.05) << "id " << id;
        }
    }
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

// The contact stage computes wall contacts only for the particles with wall
// candidates, and the others' wall force is zero from the rebuild on. Three
// spheres rest on the floor; one is lifted well clear of it, which forces a
// rebuild that also re-sorts them: the lifted one (at whatever place the sort
// gives it) must feel no wall force, not the force its place held before.
TEST(wall_force, a_sphere_lifted_off_the_floor_feels_none) {
    const double r = 0.004;
    World w = floor_world(seed_law(), 2e-5);
    w.skin = 0.001;
    for (int i = 0; i < 3; ++i)
        w.particles.add(Vec3(0.02 * i, 0, r - 1e-5), Vec3::Zero(), r, 2500, 0);
    w.run(2000);
    for (std::size_t a = 0; a < 3; ++a) ASSERT_GT(w.wall_force(a).z(), 0) << a;
    const std::size_t lifted = index_of(w, 0);
    w.particles.x[lifted].z() = 0.05;
    w.particles.v[lifted] = Vec3::Zero();
    const std::uint64_t before = w.rebuilds();
    w.step();
    ASSERT_GT(w.rebuilds(), before);
    for (std::size_t a = 0; a < 3; ++a) {
        if (w.particles.cold.id[a] == 0)
            EXPECT_EQ(w.wall_force(a), Vec3::Zero()) << "the lifted sphere at place " << a;
        else
            EXPECT_GT(w.wall_force(a).z(), 0) << "id " << w.particles.cold.id[a];
    }
}

namespace {
// The centres of an nx x ny x nz lattice of 10 mm pitch, from the origin.
std::vector<Vec3> lattice(int nx, int ny, int nz) {
    std::vector<Vec3> x;
    for (int i = 0; i < nx; ++i)
        for (int j = 0; j < ny; ++j)
            for (int k = 0; k < nz; ++k)
                x.emplace_back((i + 0.5) * 0.01, (j + 0.5) * 0.01, (k + 0.5) * 0.01);
    return x;
}
}  // namespace

// A lattice of one particle per cell, 40 x 6 x 9 cells, listed in shuffled
// order: in cell order, the particles of neighbouring cells (26 each) are at
// most one slice of the two shorter axes and a row and a cell apart, 9 x 6 +
// 6 + 1 places. Sliced across another axis, the farthest would be 40 x 9 + 9 +
// 1 (x fastest) or more; along a Morton curve, hundreds.
TEST(neighbour_list, the_cell_order_keeps_neighbouring_cells_within_a_slice) {
    std::vector<Vec3> x = lattice(40, 6, 9);
    std::mt19937 rng(5);
    std::shuffle(x.begin(), x.end(), rng);
    // Cells a little narrower than the lattice's pitch: every particle lies in
    // a cell of its own, clear of the cells' faces.
    const CellGrid g = make_grid(x, 0.0099);
    const auto order = cell_order(x, g);
    std::vector<std::size_t> place(x.size());
    for (std::size_t k = 0; k < order.size(); ++k) place[order[k]] = k;
    std::size_t farthest = 0;
    for (std::size_t a = 0; a < x.size(); ++a)
        for (std::size_t b = 0; b < x.size(); ++b)
            if ((x[a] - x[b]).cwiseAbs().maxCoeff() < 0.015) {
                const std::size_t gap =
                    place[a] > place[b] ? place[a] - place[b] : place[b] - place[a];
                farthest = std::max(farthest, gap);
            }
    EXPECT_EQ(farthest, std::size_t{9 * 6 + 6 + 1});
}

// The first half of the cell order is the particles on one side of a plane
// across the longest axis: there two threads split it, and a plane crosses
// fewer pairs than a ragged prefix. A lattice of 20 x 20 x 26 cells: z is the
// longest, so the order turns at its 13th layer.
TEST(neighbour_list, the_cell_order_turns_at_a_plane_through_the_median) {
    const std::vector<Vec3> x = lattice(20, 20, 26);
    const CellGrid g = make_grid(x, 0.01);
    const auto order = cell_order(x, g);
    // Where the order first reaches a particle above the median plane, z = 0.13 m.
    std::size_t turn = 0;
    while (turn < order.size() && x[order[turn]].z() < 0.13) ++turn;
    EXPECT_EQ(turn, x.size() / 2);
    for (std::size_t k = turn; k < order.size(); ++k)
        ASSERT_GT(x[order[k]].z(), 0.13) << "the order comes back below the plane at " << k;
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

TEST(contact_history, a_far_insertion_or_removal_leaves_a_loaded_contact_alone) {
    // A sphere pressed on another and dragged sideways, as above. Spheres
    // inserted far away, and later removed, must not change its bits: the step
    // of an insertion or a removal evaluates the forces once more at the same
    // places, and that evaluation may not advance the springs a second time.
    auto drag = [](bool disturb) {
        World w;
        w.gravity = Vec3::Zero();
        w.dt = 1e-5;
        w.skin = 2e-5;
        w.set_particle_model(
            law({{"voigt_normal", {{"stiffness", "2000"}, {"damping", "0"}}},
                 {"tangential_spring", {{"stiffness", "1000"}, {"friction", "10"}}},
                 {"rolling_friction", {{"coefficient", "0.1"}, {"lever", "particle_radius"}}}}));
        const double r = 0.004;
        w.particles.add(Vec3(0.1, 0, 0), Vec3(0, 0, 0), r, 1e9, 0);
        w.particles.add(Vec3(0.1, 0, 2 * r - 1e-4), Vec3(0.01, 0, 0), r, 1e9, 0);
        if (disturb)
            w.insert_delete_stage.push_back([](World& world) {
                if (world.steps == 50 || world.steps == 90)  // one far away, then another
                    world.particles.add(Vec3(0.5 + 0.01 * static_cast<double>(world.steps), 0, 0),
                                        Vec3::Zero(), 0.004, 2500, 0);
                if (world.steps == 130) {  // and both go again
                    std::vector<char> far(world.particles.size(), 0);
                    for (std::size_t a = 0; a < far.size(); ++a)
                        far[a] = world.particles.x[a].x() > 0.3;
                    world.remove_particles(far);
                }
            });
        w.run(200);
        const std::size_t b = index_of(w, 1);
        return std::make_pair(w.particles.force[b], w.particles.x[b]);
    };
    const auto calm = drag(false), disturbed = drag(true);
    EXPECT_EQ(calm.first, disturbed.first);
    EXPECT_EQ(calm.second, disturbed.second);
    // The spring holds K_t v t = 0.02 N against the drag: a load to disturb.
    EXPECT_LT(calm.first.x(), -0.01) << "no tangential load: the test would not test it";
}
