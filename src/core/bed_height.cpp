#include "core/bed_height.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "core/world.hpp"

namespace sinterdem {
namespace {

// Whether the gauge sees particle i, without a branch (`&`, not `&&`, as
// inside_box): which particles it sees follows no order a predictor learns.
bool sees(const Particles& p, const BedGauge& g, double v2, std::size_t i) {
    bool seen = inside_box(p.x[i], g.lo, g.hi) & (p.v[i].squaredNorm() <= v2);
    for (const auto& box : g.ignore) seen &= !inside_box(p.x[i], box[0], box[1]);
    return seen;
}
double top_of(const Particles& p, const BedGauge& g, std::size_t i) {
    return p.x[i].dot(g.up) + p.radius[i];
}

// Calls top(x . up + r) for each particle the gauge sees, skipping those `skip` names.
template <class Skip, class Top>
void for_each_top(const Particles& p, const BedGauge& g, Skip skip, Top top) {
    const double v2 = g.max_speed * g.max_speed;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (!skip(i) && sees(p, g, v2, i)) top(top_of(p, g, i));
}

template <class Skip>
std::vector<double> tops_seen(const Particles& p, const BedGauge& g, Skip skip) {
    std::vector<double> tops;
    tops.reserve(p.size());
    for_each_top(p, g, skip, [&](double top) { tops.push_back(top); });
    return tops;
}

// The index of the quantile among n sorted tops.
std::size_t quantile_index(std::size_t n, const BedGauge& g) {
    return static_cast<std::size_t>(std::floor(g.quantile * static_cast<double>(n - 1)));
}

double quantile(std::vector<double> tops, const BedGauge& g) {
    if (tops.empty()) return 0;
    const std::size_t k = quantile_index(tops.size(), g);
    std::nth_element(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(k), tops.end());
    return tops[k];
}

}  // namespace

double bed_height(const Particles& p, const BedGauge& g) {
    return quantile(tops_seen(p, g, [](std::size_t) { return false; }), g);
}

double bed_height(const World& w, const BedGauge& g) {
    auto tops = tops_seen(w.particles, g, [&](std::size_t i) { return w.is_ghost(i); });
    Decomposition* d = w.decomposition;
    if (!d) return quantile(std::move(tops), g);
    // The quantile of all ranks' tops without gathering them all: the value at
    // index k of the sorted whole is the smallest of its m = n - k largest, and
    // each of those is among the m largest of its own rank.
    const auto n = static_cast<std::size_t>(d->sum(static_cast<double>(tops.size())));
    if (n == 0) return 0;
    const std::size_t k = quantile_index(n, g);
    const std::size_t m = n - k;
    if (tops.size() > m) {
        std::nth_element(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(tops.size() - m),
                         tops.end());
        tops.erase(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(tops.size() - m));
    }
    auto largest = d->gather_all(tops);
    std::nth_element(largest.begin(),
                     largest.begin() + static_cast<std::ptrdiff_t>(largest.size() - m),
                     largest.end());
    return largest[largest.size() - m];
}

namespace {

struct alignas(64) Counts {
    std::size_t seen = 0, above = 0;
};

// The particles [b, e) the gauge sees, and those of them whose top reaches
// `height`, on the raw arrays with the gauge's K ignored boxes as a constant
// count, so that the loop vectorises (through sees(), a call per particle
// with a loop over the boxes in it, the check took 3% of charging_small).
template <std::size_t K>
Counts count_seen(const World& w, const BedGauge& g, double height, std::size_t b, std::size_t e) {
    const Particles& p = w.particles;
    const double* const x = p.x.data()->data();
    const double* const v = p.v.data()->data();
    const double* const radius = p.radius.data();
    const double v2 = g.max_speed * g.max_speed;
    const Vec3 lo = g.lo, hi = g.hi;
    const double ux = g.up.x(), uy = g.up.y(), uz = g.up.z();
    std::array<std::array<Vec3, 2>, K> ignore;
    for (std::size_t k = 0; k < K; ++k) ignore[k] = g.ignore[k];
    Counts c;
    for (std::size_t i = b; i < e; ++i) {
        const double px = x[3 * i], py = x[3 * i + 1], pz = x[3 * i + 2];
        const double vx = v[3 * i], vy = v[3 * i + 1], vz = v[3 * i + 2];
        const Vec3 at(px, py, pz);
        const bool own = !w.is_ghost(i);
        bool seen = own & inside_box(at, lo, hi) & (vx * vx + vy * vy + vz * vz <= v2);
        for (std::size_t k = 0; k < K; ++k) seen &= !inside_box(at, ignore[k][0], ignore[k][1]);
        c.seen += seen;
        // top_of() written out: through Eigen's dot the loop did not vectorise.
        c.above += seen & (px * ux + py * uy + pz * uz + radius[i] >= height);
    }
    return c;
}

}  // namespace

bool bed_height_reaches(const World& w, const BedGauge& g, double height) {
    const Particles& p = w.particles;
    const double v2 = g.max_speed * g.max_speed;
    // Checked before every step until the event: each thread counts its own
    // particles (counts, so the answer does not depend on the split), and no
    // core reads the lines another is about to write.
    std::vector<Counts> part(static_cast<std::size_t>(std::max(w.threads, 1)));
    w.for_each_particle_range([&](Range r, int t) {
        Counts c;
        switch (g.ignore.size()) {
            case 0:
                c = count_seen<0>(w, g, height, r.begin, r.end);
                break;
            case 1:
                c = count_seen<1>(w, g, height, r.begin, r.end);
                break;
            case 2:
                c = count_seen<2>(w, g, height, r.begin, r.end);
                break;
            default:
                for (std::size_t i = r.begin; i < r.end; ++i) {
                    const bool counted = !w.is_ghost(i) & sees(p, g, v2, i);
                    c.seen += counted;
                    c.above += counted & (top_of(p, g, i) >= height);
                }
        }
        part[static_cast<std::size_t>(t)] = c;
    });
    std::size_t seen = 0, above = 0;
    for (const Counts& c : part) {
        seen += c.seen;
        above += c.above;
    }
    if (Decomposition* d = w.decomposition) {
        seen = static_cast<std::size_t>(d->sum(static_cast<double>(seen)));
        above = static_cast<std::size_t>(d->sum(static_cast<double>(above)));
    }
    if (seen == 0) return 0 >= height;  // bed_height is 0
    // The quantile is the k-th of the sorted tops: at least `height` when the
    // tops from the k-th on, seen - k of them, all are.
    return above >= seen - quantile_index(seen, g);
}

}  // namespace sinterdem
