#include "core/team.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace sinterdem {
namespace {

// The members of one run: who ran, on which thread, told what size.
struct Seen {
    std::mutex m;
    std::vector<int> members, sizes;
    std::vector<std::thread::id> threads;
    void note(int member, int members_told) {
        std::lock_guard<std::mutex> lock(m);
        members.push_back(member);
        sizes.push_back(members_told);
        threads.push_back(std::this_thread::get_id());
    }
};

TEST(team, every_member_runs_once_and_member_zero_is_the_caller) {
    Seen seen;
    run_team(3, [&](int member, int members) { seen.note(member, members); });
    std::vector<int> sorted = seen.members;
    std::sort(sorted.begin(), sorted.end());
    EXPECT_EQ(sorted, (std::vector<int>{0, 1, 2}));
    for (int s : seen.sizes) EXPECT_EQ(s, 3);
    for (std::size_t k = 0; k < seen.members.size(); ++k) {
        if (seen.members[k] == 0)
            EXPECT_EQ(seen.threads[k], std::this_thread::get_id());
        else
            EXPECT_NE(seen.threads[k], std::this_thread::get_id());
    }
}

TEST(team, the_limit_caps_the_team_and_a_nested_call_runs_alone) {
    const int old = set_team_limit(2);
    Seen outer, inner;
    run_team(4, [&](int member, int members) {
        outer.note(member, members);
        run_team(3, [&](int m, int ms) { inner.note(m, ms); });
    });
    set_team_limit(old);
    EXPECT_EQ(outer.members.size(), 2u);
    for (int s : outer.sizes) EXPECT_EQ(s, 2);
    // Each of the two members ran the nested team as a team of one, on its own thread.
    ASSERT_EQ(inner.members.size(), 2u);
    for (std::size_t k = 0; k < 2; ++k) {
        EXPECT_EQ(inner.members[k], 0);
        EXPECT_EQ(inner.sizes[k], 1);
    }
    EXPECT_NE(inner.threads[0], inner.threads[1]);
}

TEST(team, an_exception_comes_back_after_every_member_has_returned) {
    std::atomic<int> finished{0};
    auto job = [&](int member, int) {
        if (member == 1) throw std::runtime_error("member 1 failed");
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        ++finished;
    };
    try {
        run_team(3, job);
        FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "member 1 failed");
    }
    EXPECT_EQ(finished.load(), 2);  // members 0 and 2 ran to the end
    // The team still works after it.
    std::atomic<int> ran{0};
    run_team(3, [&](int, int) { ++ran; });
    EXPECT_EQ(ran.load(), 3);
}

// Many short runs in a row (a step runs two or three), and runs after the
// workers have gone to sleep (past their spin): no run is lost or doubled.
TEST(team, many_runs_in_a_row_and_after_a_sleep_count_every_member_once) {
    std::vector<long> per_member(2, 0);
    const int runs = 20000;
    for (int k = 0; k < runs; ++k)
        run_team(2, [&](int member, int) { ++per_member[static_cast<std::size_t>(member)]; });
    EXPECT_EQ(per_member[0], runs);
    EXPECT_EQ(per_member[1], runs);
    for (int k = 0; k < 3; ++k) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        run_team(2, [&](int member, int) { ++per_member[static_cast<std::size_t>(member)]; });
    }
    EXPECT_EQ(per_member[0], runs + 3);
    EXPECT_EQ(per_member[1], runs + 3);
}

// A team of fewer than the workers hired before: the workers left out do not
// run, and a later full team finds them all.
TEST(team, a_smaller_team_leaves_the_other_workers_out) {
    std::atomic<int> ran{0};
    run_team(4, [&](int, int) { ++ran; });
    EXPECT_EQ(ran.load(), 4);
    ran = 0;
    for (int k = 0; k < 1000; ++k) run_team(2, [&](int, int) { ++ran; });
    EXPECT_EQ(ran.load(), 2000);
    ran = 0;
    run_team(4, [&](int, int) { ++ran; });
    EXPECT_EQ(ran.load(), 4);
}

}  // namespace
}  // namespace sinterdem
