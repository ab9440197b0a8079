// The hash index behind the cell table and the contact history carried across
// rebuilds: every key inserted is found with its value, no other key is.
#include "core/key_index.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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
    CellGrid wide;  // far more cells than entries: found by hash alone
    wide.nx = wide.ny = wide.nz = CellGrid::max_cells_per_axis;
    const CellTable cells(keys, wide);
    EXPECT_FALSE(cells.dense());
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

// For every order of the axes, and cells as far out as the keys reach.
TEST(cell_table, a_key_gives_back_its_cell) {
    std::mt19937 rng(3);
    CellGrid grid;
    do {
        for (int t = 0; t < 200; ++t) {
            const std::array<int, 3> c = {static_cast<int>(rng() % CellGrid::max_cells_per_axis),
                                          static_cast<int>(rng() % CellGrid::max_cells_per_axis),
                                          static_cast<int>(rng() % CellGrid::max_cells_per_axis)};
            EXPECT_EQ(grid.cell_of_key(grid.key(c)), c);
        }
    } while (std::next_permutation(grid.axes.begin(), grid.axes.end()));
}

namespace {
// The sorted keys of `count` entries in cells of the grid drawn at random.
std::vector<std::uint64_t> random_keys(const CellGrid& grid, int count, unsigned seed) {
    std::mt19937 rng(seed);
    auto draw = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    std::vector<std::uint64_t> keys;
    for (int k = 0; k < count; ++k) {
        const int x = draw(grid.nx), y = draw(grid.ny), z = draw(grid.nz);
        keys.push_back(grid.key({x, y, z}));
    }
    std::sort(keys.begin(), keys.end());
    return keys;
}
}  // namespace

// A grid with few cells for its entries keeps a dense array of them as well:
// every cell, occupied or not, has the same run by its coordinates as by its
// key in the hash index.
TEST(cell_table, a_dense_table_finds_the_runs_of_the_hash_index) {
    CellGrid grid;
    grid.nx = 7;
    grid.ny = 5;
    grid.nz = 3;
    const std::vector<std::uint64_t> keys = random_keys(grid, 40, 11);
    const CellTable cells(keys, grid);
    ASSERT_TRUE(cells.dense());
    int occupied = 0;
    for (int z = 0; z < grid.nz; ++z)
        for (int y = 0; y < grid.ny; ++y)
            for (int x = 0; x < grid.nx; ++x) {
                const std::array<int, 3> c = {x, y, z};
                const auto by_cell = cells.find(c), by_key = cells.find(grid.key(c));
                const auto count =
                    static_cast<std::uint32_t>(std::count(keys.begin(), keys.end(), grid.key(c)));
                EXPECT_EQ(by_cell.end - by_cell.begin, count);
                EXPECT_EQ(by_key.end - by_key.begin, count);
                // An empty cell's run is empty in both, wherever it lies.
                if (count > 0) {
                    EXPECT_EQ(by_cell.begin, by_key.begin);
                    EXPECT_EQ(by_cell.end, by_key.end);
                }
                occupied += count > 0;
            }
    EXPECT_GT(occupied, 20);  // 40 entries in 105 cells
}

// A row of cells along the fastest key axis is one run: the entries of its
// occupied cells, from the first one's begin to the last one's end, and an
// empty run for a row of empty cells. Checked against the hash index for
// every row of a grid whose key axes are not x, y, z.
TEST(cell_table, a_row_of_cells_is_the_run_of_its_occupied_cells) {
    CellGrid grid;
    grid.nx = 6;
    grid.ny = 4;
    grid.nz = 5;
    grid.axes = {2, 0, 1};  // z slowest, y fastest
    const std::vector<std::uint64_t> keys = random_keys(grid, 30, 5);
    const CellTable cells(keys, grid);
    ASSERT_TRUE(cells.dense());
    int rows_with_entries = 0;
    for (int z = 0; z < grid.nz; ++z)
        for (int x = 0; x < grid.nx; ++x)
            for (int lo = 0; lo < grid.ny; ++lo)
                for (int hi = lo; hi < grid.ny; ++hi) {
                    std::uint32_t count = 0, begin = 0, end = 0;
                    for (int y = lo; y <= hi; ++y) {
                        const auto run = cells.find(grid.key({x, y, z}));
                        if (run.begin == run.end) continue;
                        if (count == 0) begin = run.begin;
                        end = run.end;
                        count += run.end - run.begin;
                    }
                    const auto row = cells.row({x, 0, z}, lo, hi);
                    EXPECT_EQ(row.end - row.begin, count)
                        << x << " " << z << " " << lo << " " << hi;
                    if (count > 0) {
                        EXPECT_EQ(row.begin, begin);
                        EXPECT_EQ(row.end, end);
                    }
                    rows_with_entries += count > 0;
                }
    EXPECT_GT(rows_with_entries, 100);
}
