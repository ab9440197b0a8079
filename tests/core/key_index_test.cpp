// The hash index behind the cell table and the contact history carried across
// rebuilds: every key inserted is found with its value, no other key is.
#include "core/key_index.hpp"

#include <gtest/gtest.h>

#include <random>
#include <set>

#include "core/cell_table.hpp"

using namespace sinterdem;

TEST(key_index, finds_every_key_inserted_and_no_other) {
    // Pair keys (low id << 32 | high id) of neighbouring ids: they differ in a few
    // low bits, which a poor hash would pile into a few slots.
    std::vector<std::uint64_t> keys;
    for (std::uint64_t a = 0; a < 200; ++a)
        for (std::uint64_t b = a + 1; b < a + 8; ++b) keys.push_back(a << 32 | b);
    KeyIndex index(keys.size());
    for (std::size_t k = 0; k < keys.size(); ++k)
        index.insert(keys[k], static_cast<std::uint32_t>(k));
    for (std::size_t k = 0; k < keys.size(); ++k) EXPECT_EQ(index.find(keys[k]), k);
    const std::set<std::uint64_t> in(keys.begin(), keys.end());
    std::mt19937_64 rng(7);
    int absent = 0;
    for (int t = 0; t < 2000; ++t) {
        const std::uint64_t key = (rng() % 210) << 32 | (rng() % 220);
        if (in.count(key)) continue;
        ++absent;
        EXPECT_EQ(index.find(key), KeyIndex::not_found) << key;
    }
    EXPECT_GT(absent, 1000);
}

TEST(cell_table, runs_of_a_sorted_key_array) {
    const std::vector<std::uint64_t> keys = {3, 3, 3, 8, 9, 9, 1000000007};
    const CellTable cells(keys);
    auto run = cells.find(3);
    EXPECT_EQ(run.begin, 0u);
    EXPECT_EQ(run.end, 3u);
    run = cells.find(9);
    EXPECT_EQ(run.begin, 4u);
    EXPECT_EQ(run.end, 6u);
    run = cells.find(1000000007);
    EXPECT_EQ(run.begin, 6u);
    EXPECT_EQ(run.end, 7u);
    run = cells.find(4);  // not occupied
    EXPECT_EQ(run.begin, run.end);
}
