#pragma once
// Fixed partition of [0, n) into one contiguous range per thread, so that work
// and the order of every sum are decided by the index, not by the scheduler.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <utility>
#include <vector>

#include "core/team.hpp"

namespace sinterdem {

struct Range {
    std::size_t begin, end;
};

inline Range thread_range(std::size_t n, int thread, int threads) {
    const std::size_t t = static_cast<std::size_t>(thread), nt = static_cast<std::size_t>(threads);
    return {n * t / nt, n * (t + 1) / nt};
}

// How many chunks for_each_chunk cuts a pass into for a team of `threads`:
// several a thread, so that a thread that finishes early takes another (one
// alone: one chunk, the pass in order).
inline std::size_t chunks_for(int threads) {
    return threads > 1 ? 8 * static_cast<std::size_t>(threads) : 1;
}

// Calls fn(Range, chunk) for each of `chunks` contiguous chunks of [0, n), in
// chunk order on one thread, or taken by a team of `threads` as its threads
// come free: for work whose cost per index varies along the range (a list
// build where fast particles crowd one part of the order). What fn writes must
// go by chunk, not by thread, so that the result does not depend on who took
// which chunk.
template <class Fn>
void for_each_chunk(std::size_t n, int threads, std::size_t chunks, Fn&& fn) {
    const auto chunk = [&](std::size_t c) { return Range{n * c / chunks, n * (c + 1) / chunks}; };
    if (threads <= 1) {
        for (std::size_t c = 0; c < chunks; ++c) fn(chunk(c), c);
        return;
    }
    std::atomic<std::size_t> next{0};
    run_team(threads, [&](int, int) {
        for (std::size_t c = next.fetch_add(1, std::memory_order_relaxed); c < chunks;
             c = next.fetch_add(1, std::memory_order_relaxed))
            fn(chunk(c), c);
    });
}

// Calls fn(Range{bounds[t], bounds[t + 1]}, t) for every range t, one per
// thread of a team (core/team.hpp). An exception in any range is rethrown
// after every range has run, the first by range. Should the team be
// smaller than asked for, a thread takes several ranges, the later first: a
// range may wait on a later one (the contact stage's crossing pairs), never
// on an earlier one.
template <class Fn>
void guarded_ranges_of(const std::vector<std::size_t>& bounds, Fn&& fn) {
    const int ranges = static_cast<int>(bounds.size()) - 1;
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranges));
    auto run = [&](int t) {
        try {
            fn(Range{bounds[static_cast<std::size_t>(t)], bounds[static_cast<std::size_t>(t) + 1]},
               t);
        } catch (...) {
            errors[static_cast<std::size_t>(t)] = std::current_exception();
        }
    };
    if (ranges <= 1) {  // no team: a team's start costs a microsecond
        if (ranges == 1) run(0);
    } else {
        run_team(ranges, [&](int k, int m) {
            for (int t = k + (ranges - 1 - k) / m * m; t >= 0; t -= m) run(t);
        });
    }
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

// The bounds of the threads' ranges of [0, n) (see thread_range): thread t's
// is [bounds[t], bounds[t + 1]).
inline std::vector<std::size_t> thread_bounds(std::size_t n, int threads) {
    const int nt = std::max(threads, 1);
    std::vector<std::size_t> bounds(static_cast<std::size_t>(nt) + 1, n);
    for (int t = 0; t < nt; ++t) bounds[static_cast<std::size_t>(t)] = thread_range(n, t, nt).begin;
    return bounds;
}

// Runs fn on every thread's range of [0, n).
template <class Fn>
void guarded_ranges(std::size_t n, int threads, Fn&& fn) {
    guarded_ranges_of(thread_bounds(n, threads), std::forward<Fn>(fn));
}

}  // namespace sinterdem
