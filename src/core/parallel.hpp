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

}  // namespace sinterdem
