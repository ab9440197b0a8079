// keep_freed_memory: a large block freed and allocated again reuses pages that
// are already mapped, so touching it again costs no page faults (a rebuild of a
// large bed frees and reallocates its lists every time).
#include "core/memory_policy.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstddef>
#include <memory>

namespace {

long minor_faults() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_minflt;
}

// Page faults taken while allocating `bytes`, writing one byte per page, and freeing.
long faults_to_touch(std::size_t bytes) {
    const long before = minor_faults();
    {
        auto block = std::make_unique_for_overwrite<char[]>(bytes);
        volatile char* p = block.get();
        for (std::size_t k = 0; k < bytes; k += 4096) p[k] = 1;
    }
    return minor_faults() - before;
}

}  // namespace

TEST(memory_policy, a_freed_large_block_is_reused_without_page_faults) {
    ASSERT_TRUE(sinterdem::keep_freed_memory());
    // 64 MB: above the 32 MB from which glibc maps every block of its own.
    constexpr std::size_t bytes = std::size_t{64} << 20;
    constexpr long pages = bytes / 4096;
    // The first time, the pages are new (a fault each, or one per huge page:
    // at least 1 in 512). This shows the count sees the faults.
    EXPECT_GT(faults_to_touch(bytes), pages / 512);
    // The second time the heap's pages are reused: a few faults at most (the
    // test's own stack and bookkeeping), against 16,384 pages.
    EXPECT_LT(faults_to_touch(bytes), pages / 100);
}
