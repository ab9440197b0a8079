#pragma once
// The kick and the drift (verlet.hpp) eight particles at a time, with AVX-512:
// their 24 doubles of x, y, z in a row are three registers as they lie in
// memory. A particle's factor (h/m) is repeated over its three doubles by one
// permute per register, and the sums of squares for the drift's measures are
// turned into lanes of eight particles by permutes, once per measure. GCC's own
// vectorisation of the loops turned each vector of x, y, z into lanes and back
// (the kicks took 8% of the settled bed's time). Each value is computed with
// the operations of the scalar loops, in their order: the same bits.
#include <cmath>

#include "core/avx512.hpp"

#if SINTERDEM_LANES_AVX512
namespace sinterdem::verlet_avx512 {

// Eight particles' factors a (one lane each) repeated as their x, y, z in a row:
// part u of three holds doubles 8u, ..., 8u + 7 of the 24.
inline __m512d repeat_by_three(__m512d a, int u) {
    // The indices made in place, constants the compiler keeps in registers (as
    // a static array they cost a test of its guard at each call).
    const __m512i part = u == 0   ? _mm512_setr_epi64(0, 0, 0, 1, 1, 1, 2, 2)
                         : u == 1 ? _mm512_setr_epi64(2, 3, 3, 3, 4, 4, 4, 5)
                                  : _mm512_setr_epi64(5, 5, 6, 6, 6, 7, 7, 7);
    // (A two-source permute of a with itself: GCC 12 warns of an uninitialised
    // source in the one-source intrinsic.)
    return _mm512_permutex2var_pd(a, part, a);
}

// v += a f, `kicks` times, for the 24 doubles of eight particles from v and
// f, a repeated by three.
inline void kick_eight(double* v, const double* f, __m512d a, int kicks) {
    for (int u = 0; u < 3; ++u) {
        const __m512d fu = _mm512_loadu_pd(f + 8 * u), au = repeat_by_three(a, u);
        __m512d vu = _mm512_loadu_pd(v + 8 * u);
        for (int k = 0; k < kicks; ++k) vu = _mm512_add_pd(vu, _mm512_mul_pd(au, fu));
        _mm512_storeu_pd(v + 8 * u, vu);
    }
}

// The 24 doubles s0, s1, s2 of eight particles' x, y, z in a row, as the lanes
// of x + y + z, one particle each (added in that order).
inline __m512d sum_of_three(__m512d s0, __m512d s1, __m512d s2) {
    // Doubles 0 to 15 (s0 and s1) first, then s2's in the last lanes.
    const __m512i x01 = _mm512_setr_epi64(0, 3, 6, 9, 12, 15, 0, 0);
    const __m512i x2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 10, 13);
    const __m512i y01 = _mm512_setr_epi64(1, 4, 7, 10, 13, 0, 0, 0);
    const __m512i y2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 8, 11, 14);
    const __m512i z01 = _mm512_setr_epi64(2, 5, 8, 11, 14, 0, 0, 0);
    const __m512i z2 = _mm512_setr_epi64(0, 1, 2, 3, 4, 9, 12, 15);
    const __m512d x = _mm512_permutex2var_pd(_mm512_permutex2var_pd(s0, x01, s1), x2, s2);
    const __m512d y = _mm512_permutex2var_pd(_mm512_permutex2var_pd(s0, y01, s1), y2, s2);
    const __m512d z = _mm512_permutex2var_pd(_mm512_permutex2var_pd(s0, z01, s1), z2, s2);
    return _mm512_add_pd(_mm512_add_pd(x, y), z);
}

// max(m, d2), with d2 infinite where it is not a number (as finite_max()).
inline __m512d finite_max(__m512d m, __m512d d2) {
    const __m512d huge = _mm512_set1_pd(HUGE_VAL);
    const __m512d d = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(d2, huge, _CMP_LE_OQ), huge, d2);
    return _mm512_mask_max_pd(m, 0xFF, m, d);  // (merging form: GCC 12 warns of the plain one)
}

}  // namespace sinterdem::verlet_avx512
#endif
