#pragma once
// Whole-bed observables of a run: what the stats CSV of `sinterdem run` prints.
#include <cstddef>

namespace sinterdem {

class World;

struct BedStatistics {
    std::size_t particles = 0;
    double kinetic_energy = 0;  // J, translation + rotation
    double max_speed = 0;       // m/s
    double bed_height = 0;      // m: 99th percentile of the particle tops along -gravity
    double coordination = 0;    // particle-particle contacts per particle (2 C / N)
    std::size_t wall_contacts = 0;
};

BedStatistics bed_statistics(const World& w);

}  // namespace sinterdem
