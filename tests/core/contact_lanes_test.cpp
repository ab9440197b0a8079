// The batch's fast paths against its plain ones, bit for bit: the lanes that
// add_pairs() fills (eight pairs at a time with AVX-512), and their slots and
// history homes, against set_slot(), add_pair_state() and
// complete_pair_kinematics() one pair at a time, and the
// history copied in and out eight contacts at a time against a loop over each
// double. The bits matter: every run is bitwise repeatable on any thread
// count, and the fast paths must not change what a case gives.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <vector>

#include "core/pair_kinematics.hpp"

namespace sinterdem {
namespace {

bool same_bits(double a, double b) {
    return std::memcmp(&a, &b, sizeof a) == 0;
}

struct Spheres {
    std::vector<Vec3> x, v, omega;
    std::vector<double> radius, inv_mass, inv_inertia;
    SphereArrays arrays() const {
        return {x.data(),      v.data(),        omega.data(),
                radius.data(), inv_mass.data(), inv_inertia.data()};
    }
};

// Spheres of two sizes near each other, moving and spinning, with exact zeros
// in some velocities (so that a signed zero would show).
Spheres random_spheres(std::size_t n, std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    Spheres s;
    for (std::size_t k = 0; k < n; ++k) {
        s.x.emplace_back(0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
        s.v.push_back(k % 5 == 0 ? Vec3::Zero() : Vec3(u(rng), u(rng), u(rng)));
        s.omega.push_back(k % 7 == 0 ? Vec3::Zero() : Vec3(50 * u(rng), 50 * u(rng), 50 * u(rng)));
        const double r = k % 3 == 0 ? 0.004 : 0.0025 + 0.001 * u(rng);
        s.radius.push_back(r);
        s.inv_mass.push_back(1.0 / (7800 * 4.18879 * r * r * r));
        s.inv_inertia.push_back(s.inv_mass.back() / (0.4 * r * r));
    }
    return s;
}

void expect_same_lane(const Lane& a, const Lane& b, int from, int to, const char* name) {
    for (int c = from; c < to; ++c)
        EXPECT_TRUE(same_bits(a[static_cast<std::size_t>(c)], b[static_cast<std::size_t>(c)]))
            << name << " lane " << c << ": " << a[static_cast<std::size_t>(c)] << " against "
            << b[static_cast<std::size_t>(c)];
}
void expect_same_lane(const Lane3& a, const Lane3& b, int from, int to, const char* name) {
    expect_same_lane(a.x, b.x, from, to, name);
    expect_same_lane(a.y, b.y, from, to, name);
    expect_same_lane(a.z, b.z, from, to, name);
}

TEST(contact_lanes, pairs_filled_eight_at_a_time_give_the_lanes_of_one_at_a_time) {
    std::mt19937 rng(11);
    const Spheres s = random_spheres(200, rng);
    std::uniform_int_distribution<std::uint32_t> pick(0, 199);
    // The detector's lists: pair k is (owner[k], partner[k]); the touching pairs
    // are some of the places, in order.
    // The first pairs are of spheres at rest (k a multiple of 35): their
    // overlap rate is zero, and must be -0 as the plain path's is.
    std::vector<std::uint32_t> owner{0, 70, 140}, partner{35, 105, 175}, place{0, 1, 2};
    for (std::uint32_t k = 3; k < 300; ++k) {
        std::uint32_t i = pick(rng), j = pick(rng);
        if (i == j) j = (j + 1) % 200;
        owner.push_back(i);
        partner.push_back(j);
        if (k % 4 != 1) place.push_back(k);
    }
    auto fast = std::make_unique<ContactBatch>(), plain = std::make_unique<ContactBatch>();
    std::vector<double> history(6 * owner.size());
    // Runs of every length from every start a batch sees (a run starts where
    // the last one ended, and is cut at the batch's end).
    std::size_t next = 0;
    for (int c0 : {0, 1, 5, 8, 13, 31, 56, 63}) {
        for (int n = 1; c0 + n <= ContactBatch::capacity; n += 3) {
            if (next + static_cast<std::size_t>(n) > place.size()) next = 0;
            const std::uint32_t* run = place.data() + next;
            add_pairs(*fast, c0, n, s.arrays(), owner.data(), partner.data(), run, history.data(),
                      6);
            for (int e = 0; e < n; ++e) {
                plain->set_slot(c0 + e, run[e], history.data() + 6 * std::size_t{run[e]});
                add_pair_state(*plain, c0 + e, s.arrays(), owner[run[e]], partner[run[e]]);
            }
            complete_pair_kinematics(*plain, c0, c0 + n);
            const int to = c0 + n;
            expect_same_lane(fast->normal, plain->normal, c0, to, "normal");
            expect_same_lane(fast->overlap, plain->overlap, c0, to, "overlap");
            expect_same_lane(fast->overlap_rate, plain->overlap_rate, c0, to, "overlap_rate");
            expect_same_lane(fast->v_tangential, plain->v_tangential, c0, to, "v_tangential");
            expect_same_lane(fast->omega_relative, plain->omega_relative, c0, to, "omega_relative");
            expect_same_lane(fast->r_eff, plain->r_eff, c0, to, "r_eff");
            expect_same_lane(fast->inv_mass_sum, plain->inv_mass_sum, c0, to, "inv_mass_sum");
            expect_same_lane(fast->arm_i, plain->arm_i, c0, to, "arm_i");
            expect_same_lane(fast->arm_j, plain->arm_j, c0, to, "arm_j");
            expect_same_lane(fast->inv_inertia_sum, plain->inv_inertia_sum, c0, to,
                             "inv_inertia_sum");
            for (int c = c0; c < to; ++c) {
                EXPECT_EQ(fast->slot[static_cast<std::size_t>(c)],
                          plain->slot[static_cast<std::size_t>(c)])
                    << "slot of lane " << c;
                EXPECT_EQ(fast->history_home[static_cast<std::size_t>(c)],
                          plain->history_home[static_cast<std::size_t>(c)])
                    << "history home of lane " << c;
            }
            if (HasFailure()) FAIL() << "run of " << n << " pairs from lane " << c0;
            next += static_cast<std::size_t>(n);
        }
    }
}

TEST(contact_lanes, a_lane_outside_the_run_is_left_as_it_was) {
    std::mt19937 rng(5);
    const Spheres s = random_spheres(20, rng);
    std::vector<std::uint32_t> owner{0, 2, 4}, partner{1, 3, 5}, place{0, 1, 2};
    auto b = std::make_unique<ContactBatch>();
    b->overlap.fill(-7.0);
    b->slot.fill(99);
    std::vector<double> history(6 * 3);
    add_pairs(*b, 10, 3, s.arrays(), owner.data(), partner.data(), place.data(), history.data(), 6);
    for (int c = 0; c < ContactBatch::capacity; ++c) {
        const bool in_run = c >= 10 && c < 13;
        EXPECT_EQ(b->overlap[static_cast<std::size_t>(c)] == -7.0, !in_run) << "lane " << c;
        EXPECT_EQ(b->slot[static_cast<std::size_t>(c)] == 99, !in_run) << "slot of lane " << c;
    }
}

TEST(contact_lanes, the_pair_check_by_eight_finds_the_pairs_of_the_scalar_check) {
#if SINTERDEM_LANES_AVX512
    std::mt19937 rng(8);
    Spheres s = random_spheres(64, rng);
    // Sphere 1 just touches 0 (|d| = R0 + R1 exactly in doubles: not touching,
    // as the scalar check says) and sphere 3 is at NaN (touching, as !(d2 >= r2)).
    s.radius[0] = s.radius[1] = 0.5;
    s.x[0] = Vec3(0, 0, 0);
    s.x[1] = Vec3(1, 0, 0);
    s.x[3] = Vec3(std::nan(""), 0, 0);
    std::vector<std::uint32_t> i{0, 2, 3}, j{1, 0, 4};
    std::uniform_int_distribution<std::uint32_t> pick(0, 63);
    while (i.size() < 800) {
        i.push_back(pick(rng));
        j.push_back((i.back() + 1 + pick(rng) % 8) % 64);  // near in index, as in a list
    }
    int touching = 0;
    for (std::size_t k = 0; k < i.size(); k += 8) {
        const unsigned got = lanes_avx512::touching_of_eight(s.arrays(), &i[k], &j[k], 0.0);
        for (unsigned u = 0; u < 8; ++u) {
            const Vec3 d = s.x[i[k + u]] - s.x[j[k + u]];
            const double reach = s.radius[i[k + u]] + s.radius[j[k + u]];
            const bool touch = !(d.x() * d.x() + d.y() * d.y() + d.z() * d.z() >= reach * reach);
            EXPECT_EQ((got >> u) & 1u, unsigned{touch}) << "pair " << k + u;
            touching += touch;
        }
    }
    EXPECT_EQ(touching > 100 && touching < 700, true) << touching << " of 800 touch";
#else
    GTEST_SKIP() << "built without AVX-512: the scalar check alone runs";
#endif
}

TEST(contact_lanes, history_copied_by_eight_is_the_history_copied_one_by_one) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int h = 1; h <= ContactBatch::max_history; ++h) {
        for (int size : {1, 7, 8, 9, 30, 64}) {
            // Homes with gaps between them, as the checked pairs' are.
            const std::size_t stride = static_cast<std::size_t>(h) + 2;
            std::vector<double> homes(stride * 64 + 16);
            for (double& d : homes) d = u(rng);
            const std::vector<double> before = homes;
            auto b = std::make_unique<ContactBatch>();
            b->history_size = h;
            for (int c = 0; c < size; ++c)
                b->add(static_cast<std::uint32_t>(c),
                       homes.data() + stride * static_cast<std::size_t>(c));
            b->load_history();
            for (int c = 0; c < size; ++c)
                for (int e = 0; e < h; ++e)
                    ASSERT_TRUE(same_bits(
                        b->history[static_cast<std::size_t>(e)][static_cast<std::size_t>(c)],
                        before[stride * static_cast<std::size_t>(c) + static_cast<std::size_t>(e)]))
                        << "h " << h << ", size " << size << ", contact " << c << ", entry " << e;
            // The effects change it; the store writes each contact's h doubles and no others.
            for (int e = 0; e < h; ++e)
                for (int c = 0; c < ContactBatch::capacity; ++c)
                    b->history[static_cast<std::size_t>(e)][static_cast<std::size_t>(c)] =
                        100.0 * e + c;
            b->store_history();
            for (std::size_t m = 0; m < homes.size(); ++m) {
                const std::size_t c = m / stride, e = m % stride;
                const bool written =
                    c < static_cast<std::size_t>(size) && e < static_cast<std::size_t>(h);
                const double want =
                    written ? 100.0 * static_cast<double>(e) + static_cast<double>(c) : before[m];
                ASSERT_TRUE(same_bits(homes[m], want))
                    << "h " << h << ", size " << size << ", double " << m << ": " << homes[m];
            }
        }
    }
}

}  // namespace
}  // namespace sinterdem
