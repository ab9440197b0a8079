#pragma once
// The kinematics of sphere-sphere contacts, a batch at a time.
//
// The detector puts each touching pair's raw state in its lane with
// add_pair_state(): the separation x_i - x_j, the radii, the velocities and the
// inverse masses and inertias. complete_pair_kinematics() then turns the lanes
// of the whole batch into what the effects read (the unit normal, the overlap,
// the lever arms, the relative velocities, R* and m*), in one loop that the
// compiler vectorises: the square root and the three divisions per contact run
// several lanes at once (one contact at a time, the line that divided by the
// distance alone took 7% of the contact stage's samples in perf).
//
// Until complete_pair_kinematics() has run, the lanes hold:
//   normal          x_i - x_j (not unit)
//   overlap         R_i + R_j
//   arm_i, arm_j    R_i, R_j
//   v_tangential    v_i          scratch_v  v_j
//   omega_relative  omega_i      scratch_w  omega_j
//   m_eff           1/m_i + 1/m_j
#include <algorithm>
#include <array>
#include <cstdint>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "core/contact.hpp"

namespace sinterdem {

// The particles' arrays, read by the detector's inner loop element by element
// (a struct of each sphere's state, copied through Eigen's packets before it
// went into the lanes, cost more than the lanes themselves).
struct SphereArrays {
    const Vec3 *x, *v, *omega;
    const double *radius, *inv_mass, *inv_inertia;
};

// The motion of a sphere as the thread of a crossing pair's j reads it: a copy
// that the thread of i writes each contact stage, so that the other core never
// holds the lines of i's own arrays, which i's thread writes in its kick and
// drift. (The radius and inverse mass and inertia are read from their arrays:
// no step writes them, and a line that two cores only read costs neither.)
struct SphereCopy {
    Vec3 x, v, omega;
};

#if defined(__AVX512F__)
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
// machine eight scalar loads were faster. Where an intrinsic is used in its
// merging form, with a mask of all lanes, it is that GCC 12's plain form warns
// of an uninitialised source.)
inline __m512d gather(const std::uint32_t* i, const double* base) {
    return _mm512_setr_pd(base[i[0]], base[i[1]], base[i[2]], base[i[3]], base[i[4]], base[i[5]],
                          base[i[6]], base[i[7]]);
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
    const auto add = [](__m512d p, __m512d q) { return _mm512_add_pd(p, q); };
    const auto sub = [](__m512d p, __m512d q) { return _mm512_sub_pd(p, q); };
    const auto mul = [](__m512d p, __m512d q) { return _mm512_mul_pd(p, q); };
    __m512d xi, yi, zi, xj, yj, zj;
    transpose(s.x, i, xi, yi, zi);
    transpose(s.x, j, xj, yj, zj);
    const __m512d dx = sub(xi, xj), dy = sub(yi, yj), dz = sub(zi, zj);
    const __m512d ri = gather(i, s.radius), rj = gather(j, s.radius);
    const __m512d reach = add(ri, rj);
    const __m512d dist2 = add(add(mul(dx, dx), mul(dy, dy)), mul(dz, dz));
    const __m512d dist = _mm512_mask_sqrt_pd(dist2, 0xFF, dist2);  // (see gather)
    const __m512d inv_dist = _mm512_div_pd(_mm512_set1_pd(1.0), dist);
    const __m512d nx = mul(dx, inv_dist), ny = mul(dy, inv_dist), nz = mul(dz, inv_dist);
    const __m512d overlap = sub(reach, dist), half = mul(_mm512_set1_pd(0.5), overlap);
    const __m512d arm_i = sub(ri, half), arm_j = sub(rj, half);
    store(b.normal, c, valid, nx, ny, nz);
    store(b.overlap, c, valid, overlap);
    store(b.arm_i, c, valid, arm_i);
    store(b.arm_j, c, valid, arm_j);
    store(b.r_eff, c, valid, _mm512_div_pd(mul(ri, rj), reach));
    __m512d wix, wiy, wiz, wjx, wjy, wjz;
    transpose(s.omega, i, wix, wiy, wiz);
    transpose(s.omega, j, wjx, wjy, wjz);
    store(b.omega_relative, c, valid, sub(wix, wjx), sub(wiy, wjy), sub(wiz, wjz));
    transpose(s.v, i, xi, yi, zi);
    transpose(s.v, j, xj, yj, zj);
    // v_rel = (v_i - arm_i omega_i x n) - (v_j + arm_j omega_j x n)
    const __m512d vx = sub(sub(xi, mul(arm_i, sub(mul(wiy, nz), mul(wiz, ny)))),
                           add(xj, mul(arm_j, sub(mul(wjy, nz), mul(wjz, ny)))));
    const __m512d vy = sub(sub(yi, mul(arm_i, sub(mul(wiz, nx), mul(wix, nz)))),
                           add(yj, mul(arm_j, sub(mul(wjz, nx), mul(wjx, nz)))));
    const __m512d vz = sub(sub(zi, mul(arm_i, sub(mul(wix, ny), mul(wiy, nx)))),
                           add(zj, mul(arm_j, sub(mul(wjx, ny), mul(wjy, nx)))));
    const __m512d vn = add(add(mul(vx, nx), mul(vy, ny)), mul(vz, nz));
    store(b.overlap_rate, c, valid, mul(_mm512_set1_pd(-1.0), vn));  // -vn, its sign too
    store(b.v_tangential, c, valid, sub(vx, mul(vn, nx)), sub(vy, mul(vn, ny)),
          sub(vz, mul(vn, nz)));
    store(b.m_eff, c, valid,
          _mm512_div_pd(_mm512_set1_pd(1.0), add(gather(i, s.inv_mass), gather(j, s.inv_mass))));
    store(b.inv_inertia_sum, c, valid, add(gather(i, s.inv_inertia), gather(j, s.inv_inertia)));
}

// Which of the eight pairs (i[u], j[u]) touch: the pair check's comparison,
// !(|x_i - x_j|^2 >= (R_i + R_j)^2), with the same operations (so the same
// pairs, a NaN included), eight pairs at a time.
inline __mmask8 touching_of_eight(const SphereArrays& s, const std::uint32_t* i,
                                  const std::uint32_t* j) {
    __m512d xi, yi, zi, xj, yj, zj;
    transpose(s.x, i, xi, yi, zi);
    transpose(s.x, j, xj, yj, zj);
    const __m512d dx = _mm512_sub_pd(xi, xj), dy = _mm512_sub_pd(yi, yj),
                  dz = _mm512_sub_pd(zi, zj);
    const __m512d d2 = _mm512_add_pd(_mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
                                     _mm512_mul_pd(dz, dz));
    const __m512d reach = _mm512_add_pd(gather(i, s.radius), gather(j, s.radius));
    return _mm512_cmp_pd_mask(d2, _mm512_mul_pd(reach, reach), _CMP_NGE_UQ);
}

}  // namespace lanes_avx512
#endif

// Puts the raw state of spheres i and j in lane c (see above).
inline void set_pair_lanes(ContactBatch& b, int c, const double* xi, const double* vi,
                           const double* wi, double ri, double inv_mi, double inv_ii,
                           const double* xj, const double* vj, const double* wj, double rj,
                           double inv_mj, double inv_ij) {
    b.normal.x[c] = xi[0] - xj[0];
    b.normal.y[c] = xi[1] - xj[1];
    b.normal.z[c] = xi[2] - xj[2];
    b.overlap[c] = ri + rj;
    b.arm_i[c] = ri;
    b.arm_j[c] = rj;
    b.v_tangential.set(c, vi);
    b.scratch_v.set(c, vj);
    b.omega_relative.set(c, wi);
    b.scratch_w.set(c, wj);
    b.m_eff[c] = inv_mi + inv_mj;
    b.inv_inertia_sum[c] = inv_ii + inv_ij;
}

inline void add_pair_state(ContactBatch& b, int c, const SphereArrays& s, std::uint32_t i,
                           std::uint32_t j) {
    set_pair_lanes(b, c, s.x[i].data(), s.v[i].data(), s.omega[i].data(), s.radius[i],
                   s.inv_mass[i], s.inv_inertia[i], s.x[j].data(), s.v[j].data(), s.omega[j].data(),
                   s.radius[j], s.inv_mass[j], s.inv_inertia[j]);
}

// The same with sphere i's motion from its copy.
inline void add_pair_state(ContactBatch& b, int c, const SphereCopy& copy, const SphereArrays& s,
                           std::uint32_t i, std::uint32_t j) {
    set_pair_lanes(b, c, copy.x.data(), copy.v.data(), copy.omega.data(), s.radius[i],
                   s.inv_mass[i], s.inv_inertia[i], s.x[j].data(), s.v[j].data(), s.omega[j].data(),
                   s.radius[j], s.inv_mass[j], s.inv_inertia[j]);
}

// The complete lanes (raw state and kinematics) of n pairs in lanes c0, c0 + 1,
// ...: pair e is the owner and partner at place[e] (owner[place[e]],
// partner[place[e]]). The same lanes, bit for bit, as add_pair_state() for
// each pair and then complete_pair_kinematics(). With AVX-512, eight pairs at
// a time: each sphere's x, y and z are one load, eight of them turn into three
// lanes in registers, the kinematics run there, and each lane takes one store
// of eight (the raw lanes' twenty scalar stores a pair, and the kinematics'
// pass over them, are not made).
inline void complete_pair_kinematics(ContactBatch& b, int from, int to);
inline void add_pair_states(ContactBatch& b, int c0, int n, const SphereArrays& s,
                            const std::uint32_t* owner, const std::uint32_t* partner,
                            const std::uint32_t* place) {
#if defined(__AVX512F__)
    for (int e = 0; e < n; e += 8) {
        const int m = std::min(8, n - e);
        const auto valid = static_cast<__mmask8>((1u << m) - 1u);
        std::array<std::uint32_t, 8> is, js;  // a lane past n repeats pair 0 (not stored)
        for (int u = 0; u < 8; ++u) {
            const std::uint32_t k = place[e + (u < m ? u : 0)];
            is[static_cast<std::size_t>(u)] = owner[k];
            js[static_cast<std::size_t>(u)] = partner[k];
        }
        lanes_avx512::fill(b, c0 + e, valid, s, is.data(), js.data());
    }
#else
    for (int e = 0; e < n; ++e) {
        const std::uint32_t k = place[e];
        add_pair_state(b, c0 + e, s, owner[k], partner[k]);
    }
    complete_pair_kinematics(b, c0, c0 + n);
#endif
}

// The contact point lies midway in the overlap: arm = R - d/2 on each side.
// Lanes [from, to).
inline void complete_pair_kinematics(ContactBatch& b, int from, int to) {
#pragma GCC ivdep
    for (int k = from; k < to; ++k) {
        const double dx = b.normal.x[k], dy = b.normal.y[k], dz = b.normal.z[k];
        const double reach = b.overlap[k], ri = b.arm_i[k], rj = b.arm_j[k];
        const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
        const double inv_dist = 1.0 / dist;
        const double nx = dx * inv_dist, ny = dy * inv_dist, nz = dz * inv_dist;
        const double overlap = reach - dist;
        const double arm_i = ri - 0.5 * overlap, arm_j = rj - 0.5 * overlap;
        const double wix = b.omega_relative.x[k], wiy = b.omega_relative.y[k],
                     wiz = b.omega_relative.z[k];
        const double wjx = b.scratch_w.x[k], wjy = b.scratch_w.y[k], wjz = b.scratch_w.z[k];
        // v_rel = (v_i - arm_i omega_i x n) - (v_j + arm_j omega_j x n)
        const double vx = (b.v_tangential.x[k] - arm_i * (wiy * nz - wiz * ny)) -
                          (b.scratch_v.x[k] + arm_j * (wjy * nz - wjz * ny));
        const double vy = (b.v_tangential.y[k] - arm_i * (wiz * nx - wix * nz)) -
                          (b.scratch_v.y[k] + arm_j * (wjz * nx - wjx * nz));
        const double vz = (b.v_tangential.z[k] - arm_i * (wix * ny - wiy * nx)) -
                          (b.scratch_v.z[k] + arm_j * (wjx * ny - wjy * nx));
        const double vn = vx * nx + vy * ny + vz * nz;
        b.normal.x[k] = nx;
        b.normal.y[k] = ny;
        b.normal.z[k] = nz;
        b.overlap[k] = overlap;
        b.arm_i[k] = arm_i;
        b.arm_j[k] = arm_j;
        b.overlap_rate[k] = -vn;
        b.v_tangential.x[k] = vx - vn * nx;
        b.v_tangential.y[k] = vy - vn * ny;
        b.v_tangential.z[k] = vz - vn * nz;
        b.omega_relative.x[k] = wix - wjx;
        b.omega_relative.y[k] = wiy - wjy;
        b.omega_relative.z[k] = wiz - wjz;
        b.r_eff[k] = ri * rj / reach;
        b.m_eff[k] = 1.0 / b.m_eff[k];
    }
}

}  // namespace sinterdem
