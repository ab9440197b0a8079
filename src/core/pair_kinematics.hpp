#pragma once
// The kinematics of sphere-sphere contacts, a batch at a time.
//
// The detector puts each touching pair's raw state in its lane with
// add_pair_state(): the separation x_i - x_j, the radii, the velocities and the
// inverse masses and inertias. complete_pair_kinematics() then turns the lanes
// of the whole batch into what the effects read (the unit normal, the overlap,
// the lever arms, the relative velocities and R*), in one loop that the
// compiler vectorises: the square root and the two divisions per contact run
// several lanes at once (one contact at a time, the line that divided by the
// distance alone took 7% of the contact stage's samples in perf). The sums
// 1/m_i + 1/m_j and 1/I_i + 1/I_j stay sums: an effect that needs m* or I*
// inverts them itself (most laws need neither, and a division is not free).
//
// add_pairs() does both for a run of pairs, their slots too, and with AVX-512 does them
// eight pairs at a time in registers (pair_lanes_avx512.hpp), with the same bits.
//
// Until complete_pair_kinematics() has run, the lanes hold:
//   normal          x_i - x_j (not unit)
//   overlap         R_i + R_j
//   arm_i, arm_j    R_i, R_j
//   v_tangential    v_i          scratch_v  v_j
//   omega_relative  omega_i      scratch_w  omega_j
#include <algorithm>
#include <array>
#include <cstdint>

#include "core/contact.hpp"
#include "core/pair_lanes_avx512.hpp"
#include "core/sphere_arrays.hpp"

namespace sinterdem {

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
    b.inv_mass_sum[c] = inv_mi + inv_mj;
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
    }
}

// Adds n touching pairs to lanes c0, c0 + 1, ...: pair e is the owner and
// partner at place[e] (owner[place[e]], partner[place[e]]); its slot is its
// place and its history home history + place h. Its lanes are complete (raw
// state and kinematics), the same, bit for bit, as set_slot(),
// add_pair_state() and complete_pair_kinematics() make them. With AVX-512,
// eight pairs at a time: each sphere's x, y and z are one load, eight of them
// turn into three lanes in registers, the kinematics run there, and each lane
// takes one store of eight (the raw lanes' twenty scalar stores a pair, and
// the kinematics' pass over them, are not made).
inline void add_pairs(ContactBatch& b, int c0, int n, const SphereArrays& s,
                      const std::uint32_t* owner, const std::uint32_t* partner,
                      const std::uint32_t* place, double* history, std::size_t h) {
#if SINTERDEM_LANES_AVX512
    for (int e = 0; e < n; e += 8) {
        const int m = std::min(8, n - e);
        const auto valid = static_cast<__mmask8>((1u << m) - 1u);
        std::array<std::uint32_t, 8> is, js;  // a lane past n repeats pair 0 (not stored)
        for (int u = 0; u < 8; ++u) {
            const std::uint32_t k = place[e + (u < m ? u : 0)];
            is[static_cast<std::size_t>(u)] = owner[k];
            js[static_cast<std::size_t>(u)] = partner[k];
        }
        lanes_avx512::set_slots(b, c0 + e, valid, place + e, history, h);
        lanes_avx512::fill(b, c0 + e, valid, s, is.data(), js.data());
    }
#else
    for (int e = 0; e < n; ++e) {
        const std::uint32_t k = place[e];
        b.set_slot(c0 + e, k, history + std::size_t{k} * h);
        add_pair_state(b, c0 + e, s, owner[k], partner[k]);
    }
    complete_pair_kinematics(b, c0, c0 + n);
#endif
}

}  // namespace sinterdem
