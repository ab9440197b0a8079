#pragma once
// Height of a bed of particles along "up" (against gravity): a quantile of the
// particle tops (x . up + r), over the particles that a gauge sees: those in a
// region (the bed, not the chute above it) moving slower than a speed (the bed,
// not the stream falling onto it). The default gauge sees every particle and
// takes the 99th percentile, so the few still bouncing on top do not count.
// Used by the "bed_height >= ..." events, the bed statistics and the probe.
#include <array>
#include <limits>
#include <string>
#include <vector>

#include "core/particles.hpp"

namespace sinterdem {

class World;

struct BedGauge {
    Vec3 up = Vec3::UnitZ();
    Vec3 lo = Vec3::Constant(-std::numeric_limits<double>::infinity());
    Vec3 hi = Vec3::Constant(std::numeric_limits<double>::infinity());
    double max_speed = std::numeric_limits<double>::infinity();  // m/s
    double quantile = 0.99;                                      // in (0, 1]
    // Columns the gauge does not see: a particle whose centre lies in one of
    // these boxes (equipment footprints, unbounded along up) is not bed, such as
    // the spheres resting on a ventilation bar.
    std::vector<std::array<Vec3, 2>> ignore;
};

// Up, against gravity; +z when there is no gravity.
inline Vec3 up_from_gravity(const Vec3& gravity) {
    return gravity.norm() > 0 ? Vec3(-gravity.normalized()) : Vec3::UnitZ();
}

// 0 when the gauge sees no particle.
double bed_height(const Particles& p, const BedGauge& gauge);
// The same over every rank's particles when the world is decomposed (ghosts skipped).
double bed_height(const World& w, const BedGauge& gauge);
inline double bed_height(const Particles& p) {
    return bed_height(p, BedGauge{});
}

// bed_height(w, gauge) >= height, decided by counting the tops at or above
// `height` instead of selecting the quantile: one pass with no array of tops and
// no selection, for the events that are asked before every step (a wall's
// start_when cost 3% of the charging case's small version as a quantile).
bool bed_height_reaches(const World& w, const BedGauge& gauge, double height);

// "bed_height >= 630 mm": true once the gauge reads at least `height`.
struct BedEvent {
    double height = 0;  // m
    BedGauge gauge;
    std::vector<std::string> ignore_walls;  // names, resolved into gauge.ignore by the case
    std::string origin;                     // where the event was given, for messages
    bool reached(const World& w) const { return bed_height_reaches(w, gauge, height); }
};

}  // namespace sinterdem
