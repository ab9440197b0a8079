#pragma once
// The contacts between particles i and partners j (other particles or wall
// features), in batches, as the detector fills them and the effects of the
// contact law read and complete them. Particle-particle and particle-wall
// contacts use the same batch.
//
// Conventions: `normal` is the unit vector from j to i, so a repulsive force on i
// is along +normal. `overlap` d > 0. The contact point lies at arm_i from the
// centre of i along -normal and at arm_j from the centre of j along +normal.
//
// A batch is laid out by field (one lane per contact), so that an effect's loop
// over the contacts of a batch runs several contacts at once in SIMD registers.
// An effect must compute each lane from that lane alone, with no branch that
// another lane could change: the compiler then vectorises it, and the result of
// a contact does not depend on its place in the batch (see -ffp-contract=off in
// CMakeLists.txt), which keeps runs bitwise repeatable for any thread count.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include "core/avx512.hpp"  // the AVX-512 paths: lanes moved eight contacts at a time
#include "core/vec3.hpp"

namespace sinterdem {

inline constexpr int batch_capacity = 64;
using Lane = std::array<double, batch_capacity>;

// Three lanes: the x, y and z of one vector per contact.
struct Lane3 {
    alignas(64) Lane x;
    alignas(64) Lane y;
    alignas(64) Lane z;
    Vec3 at(int k) const { return {x[k], y[k], z[k]}; }
    void set(int k, const Vec3& v) { set(k, v.data()); }
    void set(int k, const double* v) {  // from x, y, z in a row
        x[k] = v[0];
        y[k] = v[1];
        z[k] = v[2];
    }
};

struct ContactBatch {
    static constexpr int capacity = batch_capacity;
    // Doubles of history a law may keep per contact (the sum over its effects).
    static constexpr int max_history = 12;
    int size = 0;

    // Filled by the detector (for particle pairs, by complete_pair_kinematics()
    // from the raw state the detector put in; see pair_kinematics.hpp).
    Lane3 normal;                      // unit, from j to i
    alignas(64) Lane overlap;          // d, m
    alignas(64) Lane overlap_rate;     // dd/dt, m/s (> 0 while approaching)
    Lane3 v_tangential;                // velocity of i relative to j at the contact point,
                                       // tangential part
    Lane3 omega_relative;              // omega_i - omega_j
    alignas(64) Lane r_eff;            // R* = Ri Rj/(Ri+Rj); Ri for a wall
    alignas(64) Lane inv_mass_sum;     // 1/mi + 1/mj (1/mi for a wall), 1/kg: m* is its inverse
    alignas(64) Lane arm_i;            // lever arm from the centre of i to the contact point, m
    alignas(64) Lane arm_j;            // the same for j (0 for a wall)
    alignas(64) Lane inv_inertia_sum;  // 1/Ii + 1/Ij (1/Ii for a wall), 1/(kg m^2)
    Lane3 scratch_v, scratch_w;        // the detector's own (see pair_kinematics.hpp)
    // The law's history of each contact (zero at first touch), copied in by
    // load_history() and back by store_history(); effects read and write it here.
    std::array<Lane, max_history> history;

    // Results, accumulated by the effects in stage order.
    alignas(64) Lane fn_repulsive;  // normal force of the normal effect (spring + dashpot), N
    alignas(64) Lane fn_adhesion;   // magnitude of the attractive normal force, N
    alignas(64) Lane kn;  // normal stiffness of this contact (set by the normal effect), N/m
    Lane3 force;          // on i; the force on j is -force
    Lane3 torque_i;       // on i, about its centre
    Lane3 torque_j;       // on j, about its centre

    std::array<std::uint32_t, capacity> slot;  // where the result goes (pair or particle index)
    std::array<double*, capacity> history_home;
    int history_size = 0;  // doubles of history per contact, set by the detector

    // The three history lanes of a vector an effect keeps from `offset` on.
    struct HistoryVector {
        Lane& x;
        Lane& y;
        Lane& z;
    };
    HistoryVector history_vector(int offset) {
        const auto o = static_cast<std::size_t>(offset);
        return {history[o], history[o + 1], history[o + 2]};
    }

    bool full() const { return size == capacity; }
    // Adds a contact whose history (history_size doubles) lives at `home`; the
    // detector then fills the inputs of lane size - 1. Returns the lane. Its
    // results are zeroed by clear_results(), before the law runs.
    int add(std::uint32_t where, double* home) {
        const int k = size++;
        set_slot(k, where, home);
        return k;
    }
    // Where lane k's results go and its history lives, for a detector that
    // fills lanes [size, size + m) itself and then sets size once: through
    // add(), a store to `slot` (a uint32) may alias `size`, which is then
    // loaded again for every contact.
    void set_slot(int k, std::uint32_t where, double* home) {
        slot[static_cast<std::size_t>(k)] = where;
        history_home[static_cast<std::size_t>(k)] = home;
    }
    // Sets the results of every lane to zero, before the effects add to them
    // (a pass over whole lanes, not twelve scalar stores per contact in add()).
    void clear_results() {
        for (Lane* lane :
             {&fn_repulsive, &fn_adhesion, &kn, &force.x, &force.y, &force.z, &torque_i.x,
              &torque_i.y, &torque_i.z, &torque_j.x, &torque_j.y, &torque_j.z}) {
#if SINTERDEM_LANES_AVX512
            // Eight lanes a store, up to the next multiple of eight (the lanes
            // past size are not read): GCC made each lane a call to memset.
            for (int c = 0; c < size; c += 8)
                _mm512_storeu_pd(lane->data() + c, _mm512_setzero_pd());
#else
            std::fill_n(lane->begin(), size, 0.0);
#endif
        }
    }
    // Copies each contact's history in from its home, before the effects run.
    void load_history() {
#if SINTERDEM_LANES_AVX512
        if (history_size > 0 && history_size <= 8) return load_history_by_eight();
#endif
        with_history_size([&]<int h>() {
            for (int k = 0; k < size; ++k)
                for (int e = 0; e < h; ++e) history[e][k] = history_home[k][e];
        });
    }
    // Copies each contact's history back to its home.
    void store_history() {
#if SINTERDEM_LANES_AVX512
        if (history_size > 0 && history_size <= 8) return store_history_by_eight();
#endif
        with_history_size([&]<int h>() {
            for (int k = 0; k < size; ++k)
                for (int e = 0; e < h; ++e) history_home[k][e] = history[e][k];
        });
    }

  private:
#if SINTERDEM_LANES_AVX512
    // The history of eight contacts at a time, up to eight doubles each: their
    // eight records (one masked load or store each) turned into lanes, or back,
    // in registers (one by one, six loads and six stores a contact took a
    // fourteenth of the settled bed's time).
    void load_history_by_eight() {
        const auto row_mask = static_cast<__mmask8>((1u << history_size) - 1u);
        for (int c = 0; c < size; c += 8) {
            __m512d r[8];
            for (int u = 0; u < 8; ++u)  // a lane past size repeats contact c (not read)
                r[u] = _mm512_maskz_loadu_pd(
                    row_mask, history_home[static_cast<std::size_t>(c + (c + u < size ? u : 0))]);
            transpose8(r);
            for (int e = 0; e < history_size; ++e)
                _mm512_storeu_pd(history[static_cast<std::size_t>(e)].data() + c, r[e]);
        }
    }
    void store_history_by_eight() {
        const auto row_mask = static_cast<__mmask8>((1u << history_size) - 1u);
        for (int c = 0; c < size; c += 8) {
            __m512d r[8];
            for (int e = 0; e < 8; ++e)
                r[e] = e < history_size
                           ? _mm512_loadu_pd(history[static_cast<std::size_t>(e)].data() + c)
                           : _mm512_setzero_pd();
            transpose8(r);
            const int rows = std::min(8, size - c);
            for (int u = 0; u < rows; ++u)
                _mm512_mask_storeu_pd(history_home[static_cast<std::size_t>(c + u)], row_mask,
                                      r[u]);
        }
    }
    // The 8 x 8 doubles in r, rows to columns.
    static void transpose8(__m512d (&r)[8]) {
        __m512d t[8];
        // (Permutes only: GCC 12's unpack intrinsics warn of an uninitialised source.)
        const __m512i lo1 = _mm512_setr_epi64(0, 8, 2, 10, 4, 12, 6, 14);
        const __m512i hi1 = _mm512_setr_epi64(1, 9, 3, 11, 5, 13, 7, 15);
        for (std::size_t u = 0; u < 8; u += 2) {  // pairs of rows, element by element
            t[u] = _mm512_permutex2var_pd(r[u], lo1, r[u + 1]);
            t[u + 1] = _mm512_permutex2var_pd(r[u], hi1, r[u + 1]);
        }
        const __m512i lo2 = _mm512_setr_epi64(0, 1, 8, 9, 4, 5, 12, 13);
        const __m512i hi2 = _mm512_setr_epi64(2, 3, 10, 11, 6, 7, 14, 15);
        for (std::size_t u = 0; u < 8; u += 4) {  // then pairs of two
            r[u] = _mm512_permutex2var_pd(t[u], lo2, t[u + 2]);
            r[u + 1] = _mm512_permutex2var_pd(t[u + 1], lo2, t[u + 3]);
            r[u + 2] = _mm512_permutex2var_pd(t[u], hi2, t[u + 2]);
            r[u + 3] = _mm512_permutex2var_pd(t[u + 1], hi2, t[u + 3]);
        }
        const __m512i lo4 = _mm512_setr_epi64(0, 1, 2, 3, 8, 9, 10, 11);
        const __m512i hi4 = _mm512_setr_epi64(4, 5, 6, 7, 12, 13, 14, 15);
        for (std::size_t u = 0; u < 4; ++u) {  // then fours
            t[u] = _mm512_permutex2var_pd(r[u], lo4, r[u + 4]);
            t[u + 4] = _mm512_permutex2var_pd(r[u], hi4, r[u + 4]);
        }
        for (std::size_t u = 0; u < 8; ++u) r[u] = t[u];
    }
#endif
    // Calls f.template operator()<h>() with h = history_size as a constant, so
    // that the per-contact copies are unrolled: a loop over a run-time count of
    // a few doubles cost more than the copies themselves.
    template <class F>
    void with_history_size(F&& f) const {
        [&]<int... h>(std::integer_sequence<int, h...>) {
            ((history_size == h ? (f.template operator()<h>(), true) : false) || ...);
        }
        (std::make_integer_sequence<int, max_history + 1>{});
    }
};

struct StepContext {
    double dt;  // s
};

}  // namespace sinterdem
