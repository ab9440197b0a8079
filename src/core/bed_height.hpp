#pragma once
// Height of a bed of particles: a high quantile (99% by default) of the particle
// tops z + r, so that the few particles still bouncing on top do not count.
// Used by the "bed_height >= ..." motion event and by the bed statistics.
#include "core/particles.hpp"

namespace sinterdem {

double bed_height(const Particles& p, double quantile = 0.99);

}  // namespace sinterdem
