#pragma once
// The contact stage's data eight contacts at a time, with AVX-512: the pair
// check, and the lanes of the touching pairs with their kinematics. Each
// function computes what its scalar counterpart in pair_kinematics.hpp and
// world_contacts.cpp computes, with the same operations in the same order,
// so the same bits (tests/core/contact_lanes_test.cpp compares them).
// Eight spheres' x, y and z (or any three doubles in a row) become three
// registers of eight by masked loads and permutes; a lane of the batch takes
// one store of eight.
//
// Permutes and the intrinsics' merging forms (a mask of all lanes) only:
// GCC 12's plain forms of several (unpack, 128-bit shuffles, square roots,
// gathers, casts) warn of an uninitialised source.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "core/contact.hpp"
#include "core/sphere_arrays.hpp"

#if SINTERDEM_LANES_AVX512
namespace sinterdem {

namespace lanes_avx512 {

// The vectors v[i[0]], ..., v[i[7]] (x, y, z in a row) as lanes of x, y and z.
inline void transpose(const Vec3* v, const std::uint32_t* i, __m512d& x, __m512d& y, __m512d& z) {
    auto two = [&](int u) {  // x y z - x y z -
        const __m512d lo = _mm512_maskz_loadu_pd(0x07, v[i[u]].data());
        return _mm512_mask_broadcast_f64x4(lo, 0xF0,
                                           _mm256_maskz_loadu_pd(0x7, v[i[u + 1]].data()));
    };
    const __m512d a = two(0), b = two(2), c = two(4), d = two(6);
    const __m512i xy = _mm512_setr_epi64(0, 4, 8, 12, 1, 5, 9, 13);
    const __m512i zz = _mm512_setr_epi64(2, 6, 10, 14, 2, 6, 10, 14);
    const __m512d ab_xy = _mm512_permutex2var_pd(a, xy, b);  // x0 x1 x2 x3 y0 y1 y2 y3
    const __m512d cd_xy = _mm512_permutex2var_pd(c, xy, d);
    const __m512d ab_z = _mm512_permutex2var_pd(a, zz, b);
    const __m512d cd_z = _mm512_permutex2var_pd(c, zz, d);
    const __m512i low = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
    const __m512i high = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
    x = _mm512_permutex2var_pd(ab_xy, low, cd_xy);
    y = _mm512_permutex2var_pd(ab_xy, high, cd_xy);
    z = _mm512_permutex2var_pd(ab_z, low, cd_z);
}

// base[i[0]], ..., base[i[7]]. (Not a gather instruction: on this project's
// machine eight scalar loads were faster.)
inline __m512d gather(const std::uint32_t* i, const double* base) {
    return _mm512_setr_pd(base[i[0]], base[i[1]], base[i[2]], base[i[3]], base[i[4]], base[i[5]],
                          base[i[6]], base[i[7]]);
}

inline __m512d add(__m512d p, __m512d q) {
    return _mm512_add_pd(p, q);
}
inline __m512d sub(__m512d p, __m512d q) {
    return _mm512_sub_pd(p, q);
}
inline __m512d mul(__m512d p, __m512d q) {
    return _mm512_mul_pd(p, q);
}

// The separation x_i - x_j of eight pairs from their spheres' places, and
// its square |x_i - x_j|^2, as the scalar pair check and set_pair_lanes()
// compute them.
struct Separation {
    __m512d dx, dy, dz, d2;
};
inline Separation separation(__m512d xi, __m512d yi, __m512d zi, __m512d xj, __m512d yj,
                             __m512d zj) {
    const __m512d dx = sub(xi, xj), dy = sub(yi, yj), dz = sub(zi, zj);
    return {dx, dy, dz, add(add(mul(dx, dx), mul(dy, dy)), mul(dz, dz))};
}

inline void store(Lane& lane, int c, __mmask8 valid, __m512d v) {
    _mm512_mask_storeu_pd(lane.data() + c, valid, v);
}
inline void store(Lane3& lane, int c, __mmask8 valid, __m512d x, __m512d y, __m512d z) {
    store(lane.x, c, valid, x);
    store(lane.y, c, valid, y);
    store(lane.z, c, valid, z);
}

// The complete lanes (as set_pair_lanes() and then complete_pair_kinematics()
// make them, the same operations in the same order, so the same bits) of the
// eight pairs (i[u], j[u]) into lanes c, ..., c + 7, of which `valid` are stored.
inline void fill(ContactBatch& b, int c, __mmask8 valid, const SphereArrays& s,
                 const std::uint32_t* i, const std::uint32_t* j) {
    // Every value of the i side first, then of the j side: eight indices live
    // at a time, not sixteen (with sixteen, GCC spilled them to the stack and
    // loaded them again for each array).
    struct Side {
        __m512d x, y, z, wx, wy, wz, vx, vy, vz, r, inv_m, inv_i;
    };
    auto side = [&](const std::uint32_t* k) __attribute__((always_inline)) {
        Side e;
        transpose(s.x, k, e.x, e.y, e.z);
        e.r = gather(k, s.radius);
        transpose(s.omega, k, e.wx, e.wy, e.wz);
        transpose(s.v, k, e.vx, e.vy, e.vz);
        e.inv_m = gather(k, s.inv_mass);
        e.inv_i = gather(k, s.inv_inertia);
        return e;
    };
    const Side si = side(i), sj = side(j);
    const auto [dx, dy, dz, d2] = separation(si.x, si.y, si.z, sj.x, sj.y, sj.z);
    const __m512d ri = si.r, rj = sj.r;
    const __m512d reach = add(ri, rj);
    const __m512d dist = _mm512_mask_sqrt_pd(d2, 0xFF, d2);  // (merging form: see above)
    const __m512d inv_dist = _mm512_div_pd(_mm512_set1_pd(1.0), dist);
    const __m512d nx = mul(dx, inv_dist), ny = mul(dy, inv_dist), nz = mul(dz, inv_dist);
    const __m512d overlap = sub(reach, dist), half = mul(_mm512_set1_pd(0.5), overlap);
    const __m512d arm_i = sub(ri, half), arm_j = sub(rj, half);
    store(b.normal, c, valid, nx, ny, nz);
    store(b.overlap, c, valid, overlap);
    store(b.arm_i, c, valid, arm_i);
    store(b.arm_j, c, valid, arm_j);
    store(b.r_eff, c, valid, _mm512_div_pd(mul(ri, rj), reach));
    const __m512d wix = si.wx, wiy = si.wy, wiz = si.wz, wjx = sj.wx, wjy = sj.wy, wjz = sj.wz;
    store(b.omega_relative, c, valid, sub(wix, wjx), sub(wiy, wjy), sub(wiz, wjz));
    // v_rel = (v_i - arm_i omega_i x n) - (v_j + arm_j omega_j x n)
    const __m512d vx = sub(sub(si.vx, mul(arm_i, sub(mul(wiy, nz), mul(wiz, ny)))),
                           add(sj.vx, mul(arm_j, sub(mul(wjy, nz), mul(wjz, ny)))));
    const __m512d vy = sub(sub(si.vy, mul(arm_i, sub(mul(wiz, nx), mul(wix, nz)))),
                           add(sj.vy, mul(arm_j, sub(mul(wjz, nx), mul(wjx, nz)))));
    const __m512d vz = sub(sub(si.vz, mul(arm_i, sub(mul(wix, ny), mul(wiy, nx)))),
                           add(sj.vz, mul(arm_j, sub(mul(wjx, ny), mul(wjy, nx)))));
    const __m512d vn = add(add(mul(vx, nx), mul(vy, ny)), mul(vz, nz));
    store(b.overlap_rate, c, valid, mul(_mm512_set1_pd(-1.0), vn));  // -vn, its sign too
    store(b.v_tangential, c, valid, sub(vx, mul(vn, nx)), sub(vy, mul(vn, ny)),
          sub(vz, mul(vn, nz)));
    store(b.inv_mass_sum, c, valid, add(si.inv_m, sj.inv_m));
    store(b.inv_inertia_sum, c, valid, add(si.inv_i, sj.inv_i));
}

// The slots (the places place[u]) and history homes (history + place[u] h) of
// lanes c, ..., c + 7, of which `valid` are stored (and read from place).
inline void set_slots(ContactBatch& b, int c, __mmask8 valid, const std::uint32_t* place,
                      double* history, std::size_t h) {
    const __m256i k = _mm256_maskz_loadu_epi32(valid, place);
    _mm256_mask_storeu_epi32(b.slot.data() + c, valid, k);
    const __m512i offset =
        _mm512_maskz_mul_epu32(0xFF, _mm512_maskz_cvtepu32_epi64(0xFF, k),
                               _mm512_set1_epi64(static_cast<long long>(h * sizeof(double))));
    const __m512i home =
        _mm512_add_epi64(_mm512_set1_epi64(reinterpret_cast<long long>(history)), offset);
    _mm512_mask_storeu_epi64(b.history_home.data() + c, valid, home);
}

// Which of the eight pairs (i[u], j[u]) touch, or come within `gap` of it
// (World::contact_reach): the pair check's comparison,
// !(|x_i - x_j|^2 >= (R_i + R_j + gap)^2), with the same operations (so the
// same pairs, a NaN included), eight pairs at a time.
inline __mmask8 touching_of_eight(const SphereArrays& s, const std::uint32_t* i,
                                  const std::uint32_t* j, double gap) {
    // The i side, then the j side (see fill).
    __m512d xi, yi, zi, xj, yj, zj;
    transpose(s.x, i, xi, yi, zi);
    const __m512d ri = gather(i, s.radius);
    transpose(s.x, j, xj, yj, zj);
    const __m512d reach = add(add(ri, gather(j, s.radius)), _mm512_set1_pd(gap));
    return _mm512_cmp_pd_mask(separation(xi, yi, zi, xj, yj, zj).d2, mul(reach, reach),
                              _CMP_NGE_UQ);
}

// Writes the places k, ..., k + 7 of the pairs in `touch` to list[0], ...,
// in order (eight places are written); returns how many there are.
inline int list_touching(std::uint32_t* list, std::uint32_t k, __mmask8 touch) {
    const __m256i places = _mm256_add_epi32(_mm256_set1_epi32(static_cast<int>(k)),
                                            _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(list),
                        _mm256_maskz_compress_epi32(touch, places));
    return __builtin_popcount(touch);
}

// The eight touch flags at `flags` (one byte each, 0 or 1) become `touch`;
// a pair whose contact ended has its history (h doubles from history + u h)
// cleared, once.
inline void update_touch_flags(std::uint8_t* flags, __mmask8 touch, double* history,
                               std::size_t h) {
    const __m128i was = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(flags));
    unsigned ended = _mm_test_epi8_mask(was, was) & ~unsigned{touch} & 0xFFu;
    for (; ended != 0; ended &= ended - 1)  // rarely taken
        std::fill_n(history + std::size_t(__builtin_ctz(ended)) * h, h, 0.0);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(flags), _mm_maskz_set1_epi8(touch, 1));
}

}  // namespace lanes_avx512

}  // namespace sinterdem
#endif
