#pragma once
// One contact between a particle i and a partner j (another particle or a wall
// feature), as the detector fills it and the effects of the contact law read and
// complete it. Particle-particle and particle-wall contacts use the same record.
//
// Conventions: `normal` is the unit vector from j to i, so a repulsive force on i
// is along +normal. `overlap` d > 0. The contact point lies at arm_i from the
// centre of i along -normal and at arm_j from the centre of j along +normal.
#include <array>
#include <cstdint>

#include "core/vec3.hpp"

namespace sinterdem {

struct Contact {
    // Filled by the detector.
    Vec3 normal;             // unit, from j to i
    double overlap;          // d, m
    double overlap_rate;     // dd/dt, m/s (> 0 while approaching)
    Vec3 v_tangential;       // velocity of i relative to j at the contact point, tangential part
    Vec3 omega_relative;     // omega_i - omega_j
    double r_eff;            // R* = Ri Rj/(Ri+Rj); Ri for a wall
    double m_eff;            // m* = mi mj/(mi+mj); mi for a wall
    double arm_i, arm_j;     // lever arms from the centres to the contact point, m
    double inv_inertia_sum;  // 1/Ii + 1/Ij (1/Ii for a wall), 1/(kg m^2)
    double* history;         // the law's history for this contact (zero at first touch)

    // Results, accumulated by the effects in stage order.
    double fn_repulsive = 0;    // normal force of the normal effect (spring + dashpot), N
    double fn_adhesion = 0;     // magnitude of the attractive normal force, N
    double kn = 0;              // normal stiffness of this contact (set by the normal effect), N/m
    Vec3 force = Vec3::Zero();  // on i; the force on j is -force
    Vec3 torque_i = Vec3::Zero();  // on i, about its centre
    Vec3 torque_j = Vec3::Zero();  // on j, about its centre
};

// Contacts are processed in small batches so that each effect runs a tight loop
// over records that stay in cache.
struct ContactBatch {
    static constexpr int capacity = 64;
    int size = 0;
    std::array<Contact, capacity> contact;
    std::array<std::uint32_t, capacity> slot;  // where the result goes (pair or particle index)

    bool full() const { return size == capacity; }
    Contact& add(std::uint32_t where) {
        slot[size] = where;
        Contact& c = contact[size++];  // the detector fills the inputs; clear the results
        c.fn_repulsive = 0;
        c.fn_adhesion = 0;
        c.kn = 0;
        c.force.setZero();
        c.torque_i.setZero();
        c.torque_j.setZero();
        return c;
    }
};

struct StepContext {
    double dt;  // s
};

}  // namespace sinterdem
