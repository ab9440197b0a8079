#pragma once
// Runs on several processes with MPI: `mpirun -np N sinterdem run case.toml`.
//
// The particles are split among the ranks by recursive coordinate bisection
// (RCB): the bed's bounding box is cut across its longest side where the
// particle count divides in proportion to the ranks on each side, and each half
// again, until every rank has a box. The cuts are placed anew at every
// neighbour-list rebuild, so a bed that fills from the bottom stays balanced.
// Each rank keeps ghost copies of the particles of other ranks within one
// interaction range (the largest diameter plus the skin) of its box; their
// positions and velocities come from their owners at every step, and a pair
// of particles on two ranks is evaluated on both (each keeps the force on its
// own particle). Particles move to the rank of their box at a rebuild, with
// the contact history of their pairs and walls. Meshes are known to every rank.
//
// mpi.h stays in mpi_domain.cpp: the rest of the code sees a Decomposition.
#include <memory>

#include "core/decomposition.hpp"
#include "core/particles.hpp"

namespace sinterdem {

class World;

// MPI_Init at construction and MPI_Finalize at destruction, only when the
// process was started by mpirun (a plain `sinterdem run` never touches MPI).
class MpiSession {
  public:
    MpiSession(int& argc, char**& argv);
    ~MpiSession();
    MpiSession(const MpiSession&) = delete;
    MpiSession& operator=(const MpiSession&) = delete;
    // Whether this process runs under mpirun with more than one rank.
    static bool active();
    // Ends every rank at once (after an error on one of them).
    [[noreturn]] static void abort(int code);
};

// The decomposition of MPI_COMM_WORLD, or null when not running under mpirun.
std::unique_ptr<Decomposition> make_mpi_decomposition();

// Figures of the last rebuilds, for the benchmark.
struct DomainCounters {
    std::size_t exchanges = 0;         // rebuilds
    std::size_t migrated = 0;          // particles that changed rank
    std::size_t ghost_copies = 0;      // ghosts received at the last rebuild
    std::size_t ghost_bytes_step = 0;  // bytes this rank sends per step between rebuilds
    double seconds_exchange = 0;       // in exchange()
    double seconds_update = 0;         // in update_ghosts()
};
const DomainCounters& domain_counters(const Decomposition& d);

// Every rank's own particles, on rank 0 in the order of their ids (empty elsewhere).
Particles gather_particles(const World& w, Decomposition& d);

}  // namespace sinterdem
