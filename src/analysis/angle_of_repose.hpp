#pragma once
// The angle of repose of a heap on a round pedestal (the pipe of the seed's
// test, section 2.2), measured as the experiment reads it and more robustly.
//
// The heap is the particles above the pipe's top (up to max_height) and within its rim. For each
// of `directions` azimuths the heap is seen from the side, as a camera sees it:
// all heap particles are projected on the vertical plane through the axis, and
// the outline on that azimuth's side is the highest particle top z + r at each
// distance from the axis (binned). A straight line is fitted to the outline's
// flank, leaving out the apex (inside apex_fraction of the rim radius) and the
// toe (outside toe_fraction), and its slope is the angle in that direction. The result is the mean
// over all directions, their spread (standard deviation) as the uncertainty, and the four sides 90
// degrees apart that the experiment read.
//
// A second reading, the fixed-base one: the angle of the line from the rim to
// the heap's top, atan(H / R) with H the highest particle top above the pipe
// and R the rim radius (tan = 2H/D). For a cone the two agree; for a deposit
// that is not a cone (a flat-topped cake with steep sides, a dome) the flank
// fit reads its top and this its height.
#include <array>
#include <vector>

#include "core/vec3.hpp"

namespace sinterdem {

class Particles;

struct HeapGeometry {
    Vec3 axis_point = Vec3::Zero();  // a point on the pipe's axis (x, y), any z
    double top = 0;                  // z of the pipe's top, m
    double rim_radius = 0;           // m
    double max_height = 0;           // m above the top that still counts as heap; 0: 2 rim radii
                                     // (a 63 degree cone): keeps the hopper's content and the
                                     // falling stream out
};

struct AngleOfReposeOptions {
    int directions = 36;
    double apex_fraction = 0.2;
    double toe_fraction = 0.9;
    double bin_width = 0;  // m; 0: the mean particle diameter of the heap
};

struct AngleOfRepose {
    double mean_deg = 0;
    double spread_deg = 0;              // standard deviation over the directions
    std::array<double, 4> sides_deg{};  // at 0, 90, 180, 270 degrees (x, y, -x, -y)
    std::vector<double> by_direction_deg;
    std::size_t heap_particles = 0;
    double apex_deg = 0;  // atan(H / R), the fixed-base reading
    bool valid = false;   // false when too few profile points (no heap yet)
};

AngleOfRepose angle_of_repose(const Particles& p, const HeapGeometry& heap,
                              const AngleOfReposeOptions& options = {});

}  // namespace sinterdem
