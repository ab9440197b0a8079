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
    for (std::size_t i = 0; i < p.size(); ++i) s.max_speed = std::max(s.max_speed, p.v[i].norm());
    BedGauge gauge;
    gauge.up = up_from_gravity(w.gravity);
    s.bed_height = bed_height(p, gauge);
    s.coordination =
        2.0 * static_cast<double>(w.particle_contacts()) / static_cast<double>(p.size());
    return s;
}

}  // namespace sinterdem
