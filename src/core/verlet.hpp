#pragma once
// The velocity-Verlet updates of the particles over a range of them, written on
// the raw arrays (the x, y and z of one particle after another) through restrict
// pointers, so that the compiler vectorises them. Through Eigen's 3-vectors, one
// particle at a time, the two kicks and the drift took 9% of the instructions of
// the settled bed (tools/results/settled_bed.md). Each component is computed
// as before (v + (h/m) F, x + dt v), so the results are the same bits. With
// AVX-512 the kick and the measured drift take eight particles at a time in
// the layout they have in memory (verlet_avx512.hpp).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "core/particles.hpp"
#include "core/verlet_avx512.hpp"

namespace sinterdem {

namespace verlet_detail {
static_assert(sizeof(Vec3) == 3 * sizeof(double), "a Vec3 array must be x, y, z, x, y, z, ...");
inline double* raw(std::vector<Vec3>& a) {
    return reinterpret_cast<double*>(a.data());
}
inline const double* raw(const std::vector<Vec3>& a) {
    return reinterpret_cast<const double*>(a.data());
}
}  // namespace verlet_detail

// v += h F / m and omega += h T / I for the particles [begin, end), `kicks`
// times over in one pass (the second half kick of a step and the first of the
// next, with the same forces: the same bits as two calls).
inline void half_kick(Particles& p, std::size_t begin, std::size_t end, double h, int kicks = 1) {
    using verlet_detail::raw;
    double* __restrict v = raw(p.v);
    double* __restrict w = raw(p.omega);
    const double* __restrict f = raw(p.force);
    const double* __restrict t = raw(p.torque);
    const double* __restrict inv_mass = p.inv_mass.data();
    const double* __restrict inv_inertia = p.inv_inertia.data();
    std::size_t i = begin;
#if SINTERDEM_LANES_AVX512
    const __m512d hv = _mm512_set1_pd(h);
    for (; i + 8 <= end; i += 8) {
        verlet_avx512::kick_eight(v + 3 * i, f + 3 * i,
                                  _mm512_mul_pd(hv, _mm512_loadu_pd(inv_mass + i)), kicks);
        verlet_avx512::kick_eight(w + 3 * i, t + 3 * i,
                                  _mm512_mul_pd(hv, _mm512_loadu_pd(inv_inertia + i)), kicks);
    }
#endif
    for (; i < end; ++i) {
        const double a = h * inv_mass[i], b = h * inv_inertia[i];
        const std::size_t k = 3 * i;
        for (int n = 0; n < kicks; ++n) {
            v[k] += a * f[k];
            v[k + 1] += a * f[k + 1];
            v[k + 2] += a * f[k + 2];
            w[k] += b * t[k];
            w[k + 1] += b * t[k + 1];
            w[k + 2] += b * t[k + 2];
        }
    }
}

namespace verlet_detail {
// A NaN compares false and so counts as infinite.
inline double finite_max(double m, double d2) {
    return std::max(m, d2 <= HUGE_VAL ? d2 : HUGE_VAL);
}

// The drift of [begin, end) and its largest squared distance from x0 (and
// speed), each times inv_margin2 when Scaled, into worst (and fastest). The
// largest values are kept in `lanes` running maxima, one for each particle of
// a group, so that the loop vectorises: with one running maximum, a chain of
// dependent max operations, it ran one particle at a time (the kick and the
// drift took 5% of the charging case, and no less on two threads than on
// one). The largest of a set is the same in any order: the same result.
template <bool Scaled, bool WithSpeed>
void drift_measured(double* __restrict x, const double* __restrict v, const double* __restrict x0,
                    const double* __restrict inv_margin2, double dt, std::size_t begin,
                    std::size_t end, double& worst, double& fastest) {
    constexpr std::size_t lanes = 8;
    std::array<double, lanes> worst_of{}, fastest_of{};
    auto one = [&](std::size_t i, double& w, double& f) {
        const std::size_t k = 3 * i;
        x[k] += dt * v[k];
        x[k + 1] += dt * v[k + 1];
        x[k + 2] += dt * v[k + 2];
        const double dx = x[k] - x0[k], dy = x[k + 1] - x0[k + 1], dz = x[k + 2] - x0[k + 2];
        const double scale = Scaled ? inv_margin2[i] : 1.0;
        w = finite_max(w, (dx * dx + dy * dy + dz * dz) * scale);
        if constexpr (WithSpeed)
            f = finite_max(f, (v[k] * v[k] + v[k + 1] * v[k + 1] + v[k + 2] * v[k + 2]) * scale);
    };
    std::size_t i = begin;
#if SINTERDEM_LANES_AVX512
    namespace lanes8 = verlet_avx512;
    static_assert(lanes == 8);
    __m512d worst8 = _mm512_setzero_pd(), fastest8 = _mm512_setzero_pd();
    const __m512d dt8 = _mm512_set1_pd(dt);
    for (; i + lanes <= end; i += lanes) {
        __m512d d2[3], v2[3];
        for (std::size_t u = 0; u < 3; ++u) {
            const std::size_t k = 3 * i + 8 * u;
            const __m512d vu = _mm512_loadu_pd(v + k);
            const __m512d xu = _mm512_add_pd(_mm512_loadu_pd(x + k), _mm512_mul_pd(dt8, vu));
            _mm512_storeu_pd(x + k, xu);
            const __m512d du = _mm512_sub_pd(xu, _mm512_loadu_pd(x0 + k));
            d2[u] = _mm512_mul_pd(du, du);
            v2[u] = _mm512_mul_pd(vu, vu);
        }
        const __m512d scale = Scaled ? _mm512_loadu_pd(inv_margin2 + i) : _mm512_set1_pd(1.0);
        worst8 = lanes8::finite_max(
            worst8, _mm512_mul_pd(lanes8::sum_of_three(d2[0], d2[1], d2[2]), scale));
        if constexpr (WithSpeed)
            fastest8 = lanes8::finite_max(
                fastest8, _mm512_mul_pd(lanes8::sum_of_three(v2[0], v2[1], v2[2]), scale));
    }
    _mm512_storeu_pd(worst_of.data(), worst8);
    _mm512_storeu_pd(fastest_of.data(), fastest8);
#endif
    for (; i + lanes <= end; i += lanes)
        for (std::size_t l = 0; l < lanes; ++l) one(i + l, worst_of[l], fastest_of[l]);
    for (; i < end; ++i) one(i, worst_of[0], fastest_of[0]);
    for (std::size_t l = 0; l < lanes; ++l) {
        worst = std::max(worst, worst_of[l]);
        fastest = std::max(fastest, fastest_of[l]);
    }
}
}  // namespace verlet_detail

// x += dt v for the particles [begin, end). Returns the largest squared distance
// of a particle from its place in `reference` (infinite where one is not finite,
// and where there is no reference, a null one); with `inv_margin2`, the largest
// squared distance times the particle's inv_margin2. With `speed2`, the largest
// squared speed (times inv_margin2 with it) goes there too, from the same pass:
// dt times its root bounds every particle's move in this step.
inline double drift(Particles& p, std::size_t begin, std::size_t end, double dt,
                    const std::vector<Vec3>* reference, const double* inv_margin2 = nullptr,
                    double* speed2 = nullptr) {
    using verlet_detail::drift_measured;
    using verlet_detail::raw;
    double* __restrict x = raw(p.x);
    const double* __restrict v = raw(p.v);
    if (speed2) *speed2 = HUGE_VAL;
    if (reference == nullptr) {
        for (std::size_t k = 3 * begin; k < 3 * end; ++k) x[k] += dt * v[k];
        return HUGE_VAL;
    }
    const double* x0 = raw(*reference);
    double worst = 0, fastest = 0;
    // One loop for each case, the tests taken out of it.
    if (inv_margin2 && speed2)
        drift_measured<true, true>(x, v, x0, inv_margin2, dt, begin, end, worst, fastest);
    else if (inv_margin2)
        drift_measured<true, false>(x, v, x0, inv_margin2, dt, begin, end, worst, fastest);
    else if (speed2)
        drift_measured<false, true>(x, v, x0, inv_margin2, dt, begin, end, worst, fastest);
    else
        drift_measured<false, false>(x, v, x0, inv_margin2, dt, begin, end, worst, fastest);
    if (speed2) *speed2 = fastest;
    return worst;
}

}  // namespace sinterdem
