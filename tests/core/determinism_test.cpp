// Determinism: the force sum runs in a fixed order per particle (gravity, walls,
// pairs as i, pairs as j), independent of how the particles are split among
// threads, so the same case gives bitwise-identical states for the same thread
// count, and also across 1 and 2 threads (the stated tolerance is zero).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "../physics/test_world.hpp"
#include "core/insertion.hpp"
#include "core/team.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

struct PourOptions {
    double prune_fraction = World{}.prune_fraction;
    double skin_lookahead = 0;
    std::uint32_t first_id = 0;  // the id of the first sphere inserted
    std::size_t large_bed_from = World{}.large_bed_from;
};

World pour(int threads, int steps, std::vector<double> shares = {}, PourOptions o = {}) {
    World w;
    w.threads = threads;
    w.prune_fraction = o.prune_fraction;
    w.skin_lookahead = o.skin_lookahead;
    w.large_bed_from = o.large_bed_from;
    w.particles.set_next_id(o.first_id);
    w.contact_shares = std::move(shares);
    w.min_particles_per_thread = 1;  // two threads really share every pass
    w.dt = 2e-5;
    w.skin = 0.002;
    w.set_particle_model(seed_law(0.002));
    add_box(w, Vec3::Zero(), Vec3(0.1, 0.1, 0.3), false);
    InsertionSpec spec;
    spec.region = InsertionRegion::make_box(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.2));
    spec.sizes = {{0.004, 0.004, 0.7}, {0.003, 0.003, 0.3}};
    spec.count = 1500;
    spec.velocity = Vec3(0, 0, -0.5);
    w.insert_delete_stage.push_back(Insertion(spec));
    w.run(static_cast<std::uint64_t>(steps));
    return w;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

}  // namespace

TEST(determinism, same_case_twice_is_bitwise_identical) {
    World a = pour(2, 5000), b = pour(2, 5000);
    ASSERT_EQ(a.particles.size(), 1500u);
    EXPECT_GT(a.particle_contacts(), 300u);  // the spheres are colliding: many contacts
    EXPECT_GT(a.wall_contacts(), 50u);
    EXPECT_TRUE(same_bits(a.particles.x, b.particles.x));
    EXPECT_TRUE(same_bits(a.particles.v, b.particles.v));
    EXPECT_TRUE(same_bits(a.particles.omega, b.particles.omega));
}

// A rebuild hands each saved contact history to its pair by the particles'
// places by id, or, when the ids run far beyond the count of particles, by a
// hash of the pair's ids: the two ways give the same bits.
TEST(determinism, pair_histories_find_their_pairs_by_place_and_by_key_alike) {
    PourOptions far_ids;
    far_ids.first_id = 50'000'000;  // more than 8 ids per sphere: by key
    World a = pour(1, 5000), b = pour(1, 5000, {}, far_ids);
    const auto& ids = b.particles.cold.id;
    ASSERT_EQ(*std::min_element(ids.begin(), ids.end()), far_ids.first_id);
    EXPECT_GT(a.rebuilds(), 20u);
    EXPECT_GT(a.particle_contacts(), 300u);
    EXPECT_TRUE(same_bits(a.particles.x, b.particles.x));
    EXPECT_TRUE(same_bits(a.particles.omega, b.particles.omega));
}

TEST(determinism, one_and_two_threads_agree_bitwise) {
    World a = pour(1, 5000), b = pour(2, 5000);
    EXPECT_TRUE(same_bits(a.particles.x, b.particles.x));
    EXPECT_TRUE(same_bits(a.particles.omega, b.particles.omega));
}

// While listed, the crossing pairs' histories live apart from the pair list's
// (World::crossing_history_); a checkpoint taken between steps must hold them
// all the same: two threads save the bytes of one, and the run goes on to the
// same bits after the save.
TEST(determinism, a_state_saved_on_two_threads_holds_the_crossing_pairs_histories) {
    World one = pour(1, 3000), two = pour(2, 3000);
    // Compared without printing them: a megabyte each.
    EXPECT_TRUE(one.save_state() == two.save_state());
    one.run(500);
    two.run(500);
    EXPECT_TRUE(same_bits(one.particles.x, two.particles.x));
    EXPECT_TRUE(same_bits(one.particles.omega, two.particles.omega));
}

// The contact stage's ranges follow the threads' measured times (thread_balance.hpp),
// so a run's split changes from run to run; fixed uneven splits, one thread's
// share six times the other's and a team of three, must still give the bits of
// one thread.
TEST(determinism, uneven_contact_shares_give_the_bits_of_one_thread) {
    World one = pour(1, 3000);
    for (const std::vector<double>& shares :
         {std::vector<double>{0.15, 0.85}, std::vector<double>{0.85, 0.15},
          std::vector<double>{0.5, 0.1, 0.4}}) {
        World w = pour(static_cast<int>(shares.size()), 3000, shares);
        EXPECT_TRUE(same_bits(one.particles.x, w.particles.x)) << shares.size() << " threads";
        EXPECT_TRUE(same_bits(one.particles.v, w.particles.v));
        EXPECT_TRUE(same_bits(one.particles.omega, w.particles.omega));
    }
}

// The crossing pairs of a range (those whose j lies in a later range) are
// evaluated by the range of their j and waited on by that of their i. Should
// the team be smaller than the ranges (here a team of one), one thread takes
// them all, the later ones first: the run ends, with the bits of one thread
// (taken in order, range 0 would wait for range 1 forever).
TEST(determinism, a_team_smaller_than_its_ranges_gives_the_bits_of_one_thread) {
    World one = pour(1, 3000);
    const int limit = set_team_limit(1);
    World w = pour(3, 3000, {0.5, 0.1, 0.4});
    set_team_limit(limit);
    EXPECT_GT(w.particle_contacts(), 300u);
    EXPECT_TRUE(same_bits(one.particles.x, w.particles.x));
    EXPECT_TRUE(same_bits(one.particles.omega, w.particles.omega));
}

TEST(determinism, a_share_that_is_not_positive_is_refused) {
    EXPECT_THROW(pour(2, 10, {0.5, 0.0}), std::invalid_argument);
    EXPECT_THROW(pour(2, 10, {1.0, -0.5}), std::invalid_argument);
}

// The pruned pair list (World::prune_fraction) leaves out only pairs that
// cannot touch before the next prune, so the contacts, and the bits, are those
// of the full list: a pair left out wrongly would start its contact a step
// late. The pour's spheres fall at 0.5 m/s into a settling heap, so lists are
// pruned again between rebuilds many times (asserted, so that the comparison
// means something), with a uniform margin and with margins by speed, on one
// thread and two.
TEST(determinism, a_pruned_pair_list_gives_the_bits_of_the_full_list) {
    for (const double lookahead : {0.0, 0.01}) {
        World full = pour(1, 4000, {}, {1.0, lookahead});
        EXPECT_EQ(full.prunes(), 0u);
        EXPECT_EQ(full.checked_pairs(), full.neighbour_list().pairs());
        for (const double fraction : {0.5, 0.25}) {
            for (const int threads : {1, 2}) {
                World w = pour(threads, 4000, {}, {fraction, lookahead});
                const std::string what = "prune_fraction " + std::to_string(fraction) +
                                         ", lookahead " + std::to_string(lookahead) + ", " +
                                         std::to_string(threads) + " thread(s)";
                EXPECT_GT(w.prunes(), 20u) << what;
                EXPECT_TRUE(same_bits(full.particles.x, w.particles.x)) << what;
                EXPECT_TRUE(same_bits(full.particles.v, w.particles.v)) << what;
                EXPECT_TRUE(same_bits(full.particles.omega, w.particles.omega)) << what;
            }
        }
    }
}

// Within run(), a step that nothing observes takes the next step's first half
// kick and drift in its contact stage, block by block (World::drift_ahead_):
// the same operations on the same values, so run(n) must give the bits of n
// calls of step(), with the pruned list (the speeds' measure) or without it
// and with margins by speed (the scaled measure), on one thread and on two.
TEST(determinism, run_drifting_ahead_gives_the_bits_of_single_steps) {
    PourOptions pruned, margins;
    margins.prune_fraction = 1;
    margins.skin_lookahead = 0.01;
    for (const PourOptions& o : {pruned, margins})
        for (int threads : {1, 2}) {
            World ahead = pour(threads, 2000, {}, o), single = pour(1, 2000, {}, o);
            // The spheres are in; without the insertion hook nothing reads the
            // particles between steps but the health check every 50 steps.
            ahead.insert_delete_stage.clear();
            single.insert_delete_stage.clear();
            const std::uint64_t before = ahead.drifts_ahead();
            ahead.run(1000);
            for (int k = 0; k < 1000; ++k) single.step();
            // All but the steps after which the health check runs (steps
            // 2050, ..., 3000, the last of them the run's last).
            EXPECT_EQ(ahead.drifts_ahead() - before, 1000u - 20);
            EXPECT_EQ(single.drifts_ahead(), 0u);
            EXPECT_GT(ahead.rebuilds(), 0u);
            EXPECT_TRUE(same_bits(ahead.particles.x, single.particles.x)) << threads;
            EXPECT_TRUE(same_bits(ahead.particles.v, single.particles.v)) << threads;
            EXPECT_TRUE(same_bits(ahead.particles.omega, single.particles.omega)) << threads;
            EXPECT_EQ(ahead.rebuilds(), single.rebuilds());
            EXPECT_EQ(ahead.prunes(), single.prunes());
        }
}

// The same with three ranges of uneven shares, on three threads and on a
// team of one that takes them all (the later ones first: range 0 drifts its
// spheres only after range 1 has read them, through its copy).
TEST(determinism, run_drifting_ahead_over_uneven_ranges_gives_the_bits_of_single_steps) {
    World single = pour(1, 2000);
    single.insert_delete_stage.clear();
    for (int k = 0; k < 500; ++k) single.step();
    for (int team : {3, 1}) {
        const int limit = set_team_limit(team);
        World ahead = pour(3, 2000, {0.5, 0.1, 0.4});
        ahead.insert_delete_stage.clear();
        ahead.run(500);
        set_team_limit(limit);
        EXPECT_GT(ahead.drifts_ahead(), 400u);
        EXPECT_TRUE(same_bits(ahead.particles.x, single.particles.x)) << "team of " << team;
        EXPECT_TRUE(same_bits(ahead.particles.v, single.particles.v)) << "team of " << team;
        EXPECT_TRUE(same_bits(ahead.particles.omega, single.particles.omega)) << "team of " << team;
    }
}

// The loops for a bed out of cache (World::large_bed_from) only prefetch: a
// pour that takes them from its first sphere gives the bits of the small
// bed's loops, stepping and drifting ahead, on one thread and on two.
TEST(determinism, the_large_bed_loops_give_the_bits_of_the_small_bed_loops) {
    PourOptions large;
    large.large_bed_from = 0;
    for (int threads : {1, 2}) {
        World small = pour(threads, 3000), big = pour(threads, 3000, {}, large);
        small.insert_delete_stage.clear();
        big.insert_delete_stage.clear();
        small.run(500);
        big.run(500);
        EXPECT_GT(big.drifts_ahead(), 400u);
        EXPECT_GT(big.wall_contacts(), 50u);  // the wall path's prefetches ran
        EXPECT_TRUE(same_bits(small.particles.x, big.particles.x)) << threads;
        EXPECT_TRUE(same_bits(small.particles.v, big.particles.v)) << threads;
        EXPECT_TRUE(same_bits(small.particles.omega, big.particles.omega)) << threads;
    }
}

// A step with observers never drifts ahead: they read the state of its end.
TEST(determinism, run_with_an_observer_takes_each_drift_in_its_own_step) {
    World w = pour(1, 200);
    std::vector<double> seen;
    w.observe_stage.push_back([&](World& world) { seen.push_back(world.particles.x[0].z()); });
    w.run(100);
    EXPECT_EQ(w.drifts_ahead(), 0u);
    EXPECT_EQ(seen.size(), 100u);
}
