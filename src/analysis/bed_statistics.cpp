#include "analysis/bed_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/bed_height.hpp"
#include "core/world.hpp"

namespace sinterdem {

BedStatistics bed_statistics(const World& w) {
    const auto& p = w.particles;
    BedStatistics s;
    s.particles = p.size();
    s.kinetic_energy = w.kinetic_energy();
    s.wall_contacts = w.wall_contacts();
    if (p.size() == 0) return s;
    std::vector<double> tops(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        s.max_speed = std::max(s.max_speed, p.v[i].norm());
        tops[i] = p.x[i].z() + p.radius[i];
    }
    // The 99th percentile ignores the few particles still bouncing on top.
    const std::size_t k =
        static_cast<std::size_t>(std::floor(0.99 * static_cast<double>(p.size() - 1)));
    std::nth_element(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(k), tops.end());
    s.bed_height = tops[k];
    s.coordination =
        2.0 * static_cast<double>(w.particle_contacts()) / static_cast<double>(p.size());
    return s;
}

}  // namespace sinterdem
