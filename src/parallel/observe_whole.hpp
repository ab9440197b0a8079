#pragma once
// Observers (statistics, probes, frames, files) see the whole bed: on one
// process directly; on several, on rank 0, with every rank's particles gathered
// and the contact counts summed (the other ranks take part in the gathering
// and skip fn).
#include "core/world.hpp"
#include "parallel/mpi_domain.hpp"

namespace sinterdem {

template <class Fn>
void observe_whole(World& w, Decomposition* d, Fn&& fn) {
    if (!d) {
        fn();
        return;
    }
    const double contacts = d->sum(static_cast<double>(w.particle_contacts()));
    const double wall_contacts = d->sum(static_cast<double>(w.wall_contacts()));
    Particles all = gather_particles(w, *d);
    if (d->rank() != 0) return;
    w.begin_view(all, static_cast<std::size_t>(contacts), static_cast<std::size_t>(wall_contacts));
    try {
        fn();
    } catch (...) {
        w.end_view(all);
        throw;
    }
    w.end_view(all);
}

}  // namespace sinterdem
