#pragma once
// The spheres' state as the contact stage's detector reads it.
#include "core/vec3.hpp"

namespace sinterdem {

// The particles' arrays, read by the detector's inner loop element by element
// (a struct of each sphere's state, copied through Eigen's packets before it
// went into the lanes, cost more than the lanes themselves).
struct SphereArrays {
    const Vec3 *x, *v, *omega;
    const double *radius, *inv_mass, *inv_inertia;
};

// The motion of a sphere as the thread of a crossing pair's j reads it: a copy
// that the thread of i writes each contact stage, so that the other core never
// holds the lines of i's own arrays, which i's thread writes in its kick and
// drift. (The radius and inverse mass and inertia are read from their arrays:
// no step writes them, and a line that two cores only read costs neither.)
struct SphereCopy {
    Vec3 x, v, omega;
};

}  // namespace sinterdem
