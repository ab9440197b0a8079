#pragma once
// Fixed partition of [0, n) into one contiguous range per thread, so that work
// and the order of every sum are decided by the index, not by the scheduler.
#include <omp.h>

#include <cstddef>

namespace sinterdem {

struct Range {
    std::size_t begin, end;
};

inline Range thread_range(std::size_t n, int thread, int threads) {
    const std::size_t t = static_cast<std::size_t>(thread), nt = static_cast<std::size_t>(threads);
    return {n * t / nt, n * (t + 1) / nt};
}

// Calls fn(Range, thread) once per thread of an OpenMP team of `threads`.
template <class Fn>
void for_each_range(std::size_t n, int threads, Fn&& fn) {
    if (threads <= 1) {  // no team: an OpenMP region costs microseconds, a small case's step
        fn(Range{0, n}, 0);
        return;
    }
#pragma omp parallel num_threads(threads)
    {
        const int t = omp_get_thread_num();
        fn(thread_range(n, t, omp_get_num_threads()), t);
    }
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
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
    for (std::size_t c = 0; c < chunks; ++c) fn(chunk(c), c);
}

}  // namespace sinterdem
