#pragma once
// The world: particles, walls, contact laws, and the named stages of one time step.
//
// One step, in this order (each stage is timed):
//   1. insert_delete  user stages that add or remove particles (insertion, sinks)
//   2. move_walls     advance each wall's rigid motion
//   3. kick_drift     first half of velocity Verlet: v += dt/2 F/m, w += dt/2 T/I, x += dt v
//   4. neighbours     rebuild cell grid, pair list and wall candidates only when some
//                     particle (or wall) moved more than half the skin; particles are
//                     re-sorted by cell, slice by slice, at each rebuild
//   5. contacts       fill contact batches from pairs and wall candidates, run the
//                     laws' effects over them, and sum forces per particle in a fixed
//                     order (bitwise identical for any thread count)
//   6. kick           second half of velocity Verlet with the new forces
//   7. observe        user stages that read the state (probes, writers)
// The shared design names a single Integrate stage after Contacts (docs/architecture.md); velocity
// Verlet needs its first half before the forces are evaluated at the new positions, hence 3 and 6.
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/contact.hpp"
#include "core/contact_model.hpp"
#include "core/decomposition.hpp"
#include "core/event.hpp"
#include "core/neighbour_list.hpp"
#include "core/particles.hpp"
#include "core/sphere_arrays.hpp"
#include "core/thread_balance.hpp"
#include "core/thread_ranges.hpp"
#include "core/wall.hpp"
#include "core/wall_load.hpp"

namespace sinterdem {

// A run that cannot go on (NaN, runaway particle): names the step and the particle.
class SimulationError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// `contacts` ends with the second half kick of velocity Verlet (block by block,
// while the particles are in cache; see World::contact_forces). Within
// World::run, a step that nothing observes may also take the next step's
// first half kick and drift there, block by block (World::drift_ahead_).
enum class Stage { insert_delete, move_walls, kick_drift, neighbours, contacts, observe };
inline constexpr int stage_count = 6;
const char* stage_name(Stage s);

class World {
  public:
    using Hook = std::function<void(World&)>;

    Particles particles;
    Vec3 gravity = Vec3(0, 0, -9.81);  // m/s^2
    double dt = 1e-5;                  // s
    double time = 0;                   // s
    std::uint64_t steps = 0;
    // What happened (core/event.hpp): appended by the parts, taken by the run.
    std::vector<Event> events;
    void log_event(std::string kind, std::string subject, std::string detail = {}) {
        events.push_back({time, steps, std::move(kind), std::move(subject), std::move(detail)});
    }
    double skin = 1e-3;  // m, Verlet skin of pair lists and wall candidates
    // Margins by speed: with skin_lookahead > 0, a particle that moves at speed
    // v at a rebuild may drift max(skin / 2, v skin_lookahead) before the next,
    // up to skin_max / 2, and its pairs and wall candidates are listed that much
    // farther out (NeighbourList::build). A falling stream then no longer sets
    // the rebuilds of a whole bed. Any choice gives the same contacts; only the
    // rebuilds and the listed pairs change. Not with a decomposition (the ghost
    // layers are as wide as the skin).
    double skin_lookahead = 0;  // s
    double skin_max = 0;        // m; 0: 4 skin
    // The widest skin a fast particle gets (twice its largest margin).
    double largest_skin() const { return std::max(skin, skin_max > 0 ? skin_max : 4 * skin); }
    // The pruned pair list (World::prune_pairs): the contact stage checks only
    // the listed pairs whose surfaces were closer, at the last prune, than
    // prune_fraction of the margins the list was built with, and prunes the
    // list again from the full one once a particle may have moved that
    // fraction of its margin (by the sum of each step's largest move). An
    // interval between rebuilds too short for a pruned list to last
    // min_steps_per_prune steps checks the full list. In (0, 1]; 1 checks
    // every listed pair. Any value gives the same contacts and the same bits;
    // only the time changes.
    double prune_fraction = 0.25;
    // The lists are also rebuilt at every step number that is a multiple of
    // this (0: only when the drift asks), so that a bed at rest reaches a
    // state a checkpoint may keep (lists_fresh) within that many steps.
    std::uint64_t rebuild_every_max = 2000;
    int threads = 1;
    // Below this many particles per thread a pass runs on one thread: a pass
    // of the team costs about 2 us (tools/team_cost.cpp), the contact stage of
    // 256 spheres near a mesh wall several times that (the pour of
    // cases/bench/, 150 to 1700 spheres, ran its contacts on one thread with
    // 1024). Results never depend on it.
    std::size_t min_particles_per_thread = 256;
    // From this many particles the contact stage takes its loops for a bed
    // whose state does not fit in the cache: prefetches along the partners'
    // front and along the wall path's chain (world_contacts.cpp). Results never
    // depend on it; only the time does.
    std::size_t large_bed_from = 40000;
    // The shares of the contact stage's work per thread, fixed (one per thread,
    // for a study of the scaling or a test of the bits); empty, the default: the
    // shares follow the threads' measured times (thread_balance.hpp).
    std::vector<double> contact_shares;
    // Blow-up guards, checked every health_every steps: a run stops with a
    // SimulationError naming the step, the particle and the contact when two
    // spheres overlap by more than max_overlap of the smaller radius, or a
    // sphere moves faster than max_speed.
    double max_overlap = 0.5;  // fraction of the smaller radius
    double max_speed = 100;    // m/s
    int health_every = 50;     // steps
    std::vector<Hook> insert_delete_stage;
    std::vector<Hook> observe_stage;

    // The split among MPI ranks; null on one process. With one, this rank's
    // particles are followed by ghost copies of other ranks' particles within
    // reach (decomposition.hpp): the contact stage uses them, while the
    // integrator, the sinks, the statistics and the checkpoints skip them.
    Decomposition* decomposition = nullptr;
    std::size_t ghost_count() const { return ghosts_; }
    std::size_t owned_count() const { return particles.size() - ghosts_; }
    bool is_ghost(std::size_t i) const { return i - ghost_begin_ < ghosts_; }
    // Calls fn(range, thread) once for each thread's range of the particles
    // (ghosts too: skip them with is_ghost), on the team of `threads` (one
    // thread for a small world), with thread < max(threads, 1): the ranges of
    // the last contact stage, so that each thread reads the particles its core
    // wrote last. For passes over every particle (events, probes) whose result
    // does not depend on the split; an exception from fn is rethrown once the
    // team is done.
    void for_each_particle_range(const std::function<void(Range, int)>& fn) const;

    // For a Decomposition at a rebuild. The particles of each list as bytes,
    // with the saved pair histories that involve them and, when
    // `with_wall_history` (a migrating particle rather than a ghost), their wall
    // contact history.
    std::vector<std::string> pack_particles(const std::vector<std::vector<std::uint32_t>>& lists,
                                            bool with_wall_history) const;
    // Appends packed particles (ghosts go after every owned particle); their pair
    // histories fill in those this rank has not saved. `what` names the sender.
    void append_particles(const std::string& bytes, bool as_ghosts, const std::string& what);
    void drop_ghosts();
    // Forgets the saved pair histories of pairs of which this rank owns neither
    // particle (their owners send the history that counts).
    void forget_foreign_history();

    // Rank 0 of a decomposed run shows observers the whole bed: begin_view swaps
    // in every rank's particles (`all`) with the global contact counts, as a world
    // of one process; end_view swaps them back. Only const use in between.
    void begin_view(Particles& all, std::size_t contacts, std::size_t wall_contacts);
    void end_view(Particles& all);
    // One state (as save_state writes) from the states of all ranks.
    std::string merge_states(const std::vector<std::string>& states) const;

    void set_particle_model(std::shared_ptr<const ContactModel> model);
    // Adds a wall with its own contact law (nullptr: the particles' law). Returns its index.
    int add_wall(std::unique_ptr<Wall> wall, std::shared_ptr<const ContactModel> model = nullptr);
    const Wall& wall(int k) const { return *walls_[static_cast<std::size_t>(k)].wall; }
    Wall& wall(int k) { return *walls_[static_cast<std::size_t>(k)].wall; }
    int wall_count() const { return static_cast<int>(walls_.size()); }

    // The shortest contact duration for particles down to min_mass, over all laws.
    ContactTime contact_time(double min_mass) const;
    // The largest reach of the laws (ContactModel::reach), m: pairs and wall
    // features that close within it are listed and enter the contact batches
    // (with overlap d > -reach), so that a term acting across a gap sees them.
    double contact_reach() const { return reach_; }
    // Throws InputError if dt exceeds contact_time / min_steps_per_contact.
    void check_time_step(double min_mass) const;
    static constexpr double min_steps_per_contact = 10;   // dt <= t_c / 10 is accepted
    static constexpr double auto_steps_per_contact = 50;  // dt = "auto" is t_c / 50

    void step();
    // n steps, the same bits as n calls of step(). Between two of them (not
    // after the last) the contact stage may take the next step's first half
    // kick and drift while its blocks are in cache, where nothing would read
    // the state in between: no insert_delete or observe hooks, no health check
    // due, no decomposition (see can_drift_ahead). If a step throws, the
    // particles may then be a drift ahead of `time` (x at t + dt, v at
    // t + dt/2); a later step() goes on from there as the run would have.
    void run(std::uint64_t n);

    // Checkpoints. A state saved while lists_fresh() (the last step rebuilt the
    // lists at the particles' current places, and nothing has moved since) is
    // loaded into the same lists, with the margins they were built with, so
    // the resumed run continues bit for bit as the uninterrupted one; and since
    // saving changes nothing, a run's bits do not depend on when it saves.
    // A state saved at another moment loads into a valid world that sums its
    // forces in another order from then on.
    bool lists_fresh() const { return lists_fresh_ && particles.size() == n_at_rebuild_; }
    std::string save_state();
    // Throws InputError naming `what` if the bytes are not a state of this world
    // (other particle count in the walls, truncated file).
    void load_state(const std::string& bytes, const std::string& what);

    // Removes the flagged particles, keeping the contact history of the others.
    void remove_particles(const std::vector<char>& flag);

    // Diagnostics.
    std::uint64_t rebuilds() const { return rebuilds_; }
    // Insertion events whose particles were added to the lists without a rebuild.
    std::uint64_t list_appends() const { return appends_; }
    // Times the pair list was pruned again between rebuilds, and the pairs the
    // contact stage checks now (listed pairs: neighbour_list().pairs()).
    std::uint64_t prunes() const { return prunes_; }
    // Contact stages that took the next step's first half kick and drift (see run()).
    std::uint64_t drifts_ahead() const { return drifts_ahead_; }
    std::size_t checked_pairs() const { return active_.size(); }
    // Touching pairs of the last step (with ghosts: those this rank counts, so
    // that the sum over ranks counts each pair once). With a contact_reach,
    // the pairs within it count too (a liquid bridge across a gap is a contact
    // of the law), and so do the wall contacts.
    std::size_t particle_contacts() const;
    std::size_t wall_contacts() const { return wall_touches_; }
    const NeighbourList& neighbour_list() const { return nbr_; }
    // Seconds per stage, estimated from every timing_every-th step; the
    // neighbour rebuilds (in `neighbours`) are rare and costly, so each is timed.
    const std::array<double, stage_count>& stage_seconds() const { return stage_seconds_; }
    static constexpr int timing_every = 8;
    // Force the walls exert on particle i in the last step.
    const Vec3& wall_force(std::size_t i) const { return wall_force_[i]; }
    // With record_wall_loads (set by the run when the case has walls: its
    // frames and wall_force probes read them), every contact
    // stage sums the loads on each wall (in the order of add_wall); with MPI
    // ranks, those of this rank's particles. replace_wall_loads() puts other
    // totals in their place (the sum over ranks, while rank 0 observes).
    bool record_wall_loads = false;
    const WallLoadTotals& wall_loads() const { return wall_loads_; }
    void replace_wall_loads(WallLoadTotals t) { wall_loads_ = std::move(t); }
    // The normal force on each feature of wall k (Wall::feature_count), summed
    // over the steps recorded (N steps; wall_loads().steps counts them): what
    // the walls' frames turn into a pressure per triangle.
    std::vector<double> wall_feature_forces(int k) const;
    double kinetic_energy() const;  // translational + rotational, J

    // Wall contact slots kept per particle (history of touched wall features).
    static constexpr int wall_slots = 8;
    // A new wall feature inherits a lost one's history when their normals are
    // within 30 degrees (cos 30 = 0.866).
    static constexpr double history_transfer_cos = 0.866;

  private:
    struct WallOverlap {
        double fraction = 0;  // of the particle's radius
        std::size_t particle = 0;
        int wall = 0;
        Vec3 at = Vec3::Zero();  // the particle's place in the contact stage
    };
    WallOverlap deepest_wall_;  // of the last contact stage
    struct WallEntry {
        std::unique_ptr<Wall> wall;
        std::shared_ptr<const ContactModel> model;
        int model_index;
        bool still = false;  // Wall::still(), asked once per contact stage
        // Wall::bounds(), asked at each rebuild and append (unbounded until then).
        Vec3 lo = Vec3::Constant(-HUGE_VAL), hi = Vec3::Constant(HUGE_VAL);
    };
    struct State;
    void check_loaded(const State& s, const std::string& what) const;
    struct SavedHistory {
        std::uint64_t key;  // low id << 32 | high id (key_of)
        bool low_is_i;
        // Written as zeros: a checkpoint stores the entries as bytes, and
        // padding left to the compiler held whatever the stack had (two runs
        // to the same state wrote different files).
        std::uint8_t unused[3];
        std::uint32_t offset;
        // The key of the pair of particles with ids a and b, in either order.
        static std::uint64_t key_of(std::uint32_t a, std::uint32_t b) {
            return std::uint64_t{std::min(a, b)} << 32 | std::max(a, b);
        }
        std::uint32_t low_id() const { return static_cast<std::uint32_t>(key >> 32); }
        std::uint32_t high_id() const { return static_cast<std::uint32_t>(key & 0xffffffffu); }
    };
    static_assert(sizeof(SavedHistory) == 16, "the checkpoint's layout of a saved history");
    // Appends entry e (its h values in `from`) to a list of saved histories.
    static void copy_history(const SavedHistory& e, const std::vector<double>& from, std::size_t h,
                             std::vector<SavedHistory>& to, std::vector<double>& to_values);
    // The first pair of row a whose j is at or past `end` (a row is sorted by j).
    std::uint32_t first_crossing(std::size_t a, std::size_t end) const;
    // The wall slots of the particles `which`, one block each in that order
    // (empty slots for a particle with none), as a checkpoint or a message keeps them.
    void wall_slots_of(const std::vector<std::uint32_t>& which, std::vector<std::uint64_t>& key,
                       std::vector<Vec3>& normal, std::vector<double>& history) const;

    void timed(Stage s, void (World::*stage)());
    void insert_delete();
    void move_walls();
    void advance(bool may_drift_ahead);  // one step
    void kick_drift();
    // The inputs of the drift's measure (see drift() in verlet.hpp), and the
    // drift of [b0, b1), its measure added to a range's largest drift and speed.
    struct DriftMeasure {
        const std::vector<Vec3>* reference;
        const double* inv_margin2;
        bool with_speed;
    };
    DriftMeasure drift_measure() const;
    // drift_of_ and speed_of_ set for `ranges` ranges to add their measures to.
    void start_drift_measure(int ranges, const DriftMeasure& m);
    void drift_and_measure(const DriftMeasure& m, std::size_t b0, std::size_t b1, double& worst,
                           double& fastest);
    // max_drift_ and prune_drift_ from the threads' drift_of_ and speed_of_.
    void take_drift_measure();
    // Whether nothing reads or changes the particles between this step's
    // contact stage and the next step's kick and drift.
    bool can_drift_ahead() const;
    void neighbours();
    // The forces at the current positions, without advancing the contacts'
    // history: the places are those of the last evaluation (particles were
    // added or removed since), whose step already advanced the springs.
    void contacts();
    // The forces at the new positions, advancing the history by the step, then
    // the second half kick.
    void contacts_and_kick();
    void contact_forces(bool then_kick, bool advance_history);
    void observe();

    void resize_per_particle();
    void rebuild();
    // With particles only appended since the last rebuild (an insertion event,
    // a few at a time), the lists can take them without a rebuild.
    bool can_append() const;
    void append_to_lists();
    void save_pair_history();
    void restore_pair_history();  // into the checked pairs, once they are pruned
    // The listed pairs the contact stage checks (active_), from the positions now
    // (every listed pair unless pruned_list_).
    void prune_pairs();
    // Every listed pair checked (active_ the whole list, in order), once the
    // histories and flags are by pair index.
    void check_every_pair();
    // Moves the histories and flags, in place, from the places of `before` (the
    // checked pairs until now, in pair order) to those of active_; a pair no
    // longer checked has none (it cannot touch), a newly checked one starts apart.
    void move_histories(const std::vector<std::uint32_t>& before);
    // After a rebuild: whether to prune in the coming interval, then prune.
    void prune_after_rebuild();
    static constexpr std::uint64_t min_steps_per_prune = 10;
    // The first place in active_ of particle a's row that holds a pair q or a later one.
    std::uint32_t first_active(std::size_t a, std::uint32_t q) const;
    void build_wall_candidates();
    void note_wall_bounds();  // each wall's bounds(), before its candidates are asked for
    // Appends particle a's wall candidates (features to `feature`, their walls to `wall`).
    void wall_candidates_of(std::size_t a, std::vector<std::uint32_t>& feature,
                            std::vector<std::uint32_t>& wall) const;
    void throw_if_blown_up() const;  // names the first particle that is not finite
    void check_health() const;       // throws SimulationError (see max_overlap)
    bool any_pair_too_deep() const;  // a listed pair overlaps by more than max_overlap
    [[noreturn]] void too_many_touches(std::size_t particle, std::size_t touches) const;
    static constexpr std::size_t max_touches = 64;  // wall touches of one particle at once
    // Gives each of particle a's wall touches a history slot (see world.cpp).
    void match_wall_slots(std::size_t a, const std::vector<WallTouch>& touches,
                          const std::vector<int>& touch_wall, std::size_t hw,
                          std::array<int, max_touches>& slot_of);
    int history_stride() const;
    // The particle law's history doubles per pair (0 before it is set).
    std::size_t pair_history_size() const {
        return models_.empty() ? 0 : static_cast<std::size_t>(models_[0]->history_size());
    }

    std::vector<WallEntry> walls_;
    std::vector<std::shared_ptr<const ContactModel>> models_;  // [0] is the particles' law
    double reach_ = 0;  // the largest of the laws' reaches (contact_reach)
    void note_reach();
    NeighbourList nbr_;
    // The history of each checked pair, by its place k in active_ (not by its
    // index in the whole list): the contact stage reads the histories as one
    // stream in the order it checks the pairs, with no gaps for the listed
    // pairs it does not check. (By index, the stream skipped a third of the
    // list, and in the bench's bed of 1.1M spheres the hardware did not fetch
    // it ahead.) pair_touching_ is by place too.
    std::vector<double> pair_history_;
    // A contact's force and torque on its sphere i (a wall contact's, or a
    // crossing pair's kept for the thread of i).
    struct TermOnI {
        Vec3 force, torque;
    };
    struct CrossingRow {
        std::uint32_t particle, first;  // the row's crossing pairs are [first, row end)
    };
    // Aligned to a cache line: the threads write their vectors' ends (a wall
    // touch, a result) all through the stage, and a line shared by two threads'
    // scratch would move between their cores at each write (false sharing).
    struct alignas(64) ContactScratch {
        std::vector<ContactBatch> batches;
        std::vector<WallTouch> touches;
        std::vector<int> touch_wall;
        std::vector<TermOnI> wall_results;
        std::vector<std::uint32_t> wall_first;
        std::vector<std::uint32_t> wall_result_wall;  // with record_wall_loads: each result's wall
        std::vector<Vec3> wall_result_normal;         // and its normal
        std::vector<WallLoad> loads;                  // and the thread's sum per wall
        std::vector<std::uint32_t> wall_result_feature;    // and the feature touched
        std::vector<std::vector<double>> feature_force;    // its normal force, summed over steps
        std::vector<Vec3> wall_particle_pairs;             // a block's wall particles' pair sums
        std::size_t pair_contacts = 0, wall_contacts = 0;  // counted in this stage
        WallOverlap deepest;
    };
    std::vector<ContactScratch> scratch_;  // one per thread of the contact stage
    // Threads for a pass over n particles: one for small passes (a team costs
    // microseconds, a small case's whole step); results never depend on it.
    int team(std::size_t n) const {
        return n < min_particles_per_thread * static_cast<std::size_t>(std::max(threads, 1))
                   ? 1
                   : std::max(threads, 1);
    }
    // The particle ranges of the contact stage's threads, by work and the
    // balance's shares (redone after each rebuild and when the shares move).
    const std::vector<std::size_t>& contact_ranges(int threads);
    std::vector<std::size_t> split_;
    std::vector<double> split_work_;  // the model work of each thread's range
    std::uint64_t split_rebuild_ = ~std::uint64_t{0};
    bool split_stale_ = false;
    ThreadBalance balance_;
    std::vector<CrossingRow> crossing_;
    // The crossing pairs the pruned list checks, listed again after each prune,
    // grouped by the thread whose range holds their j (each group in pair
    // order): thread t evaluates crossing_pairs_[crossing_split_[t],
    // crossing_split_[t + 1]) first, and publishes their results in
    // crossing_done_[t] for the threads that own their i.
    std::vector<std::uint32_t> crossing_pairs_;
    std::vector<std::uint32_t> crossing_place_;  // each one's place in active_
    std::vector<std::size_t> crossing_split_;
    // Where the thread of i finds them: the crossing pairs of crossing_[r] are
    // crossing_pairs_[crossing_slot_[m]] for m in [crossing_row_first_[r],
    // crossing_row_first_[r + 1]), in row order. Their terms on i, and whether
    // they touch, by place in crossing_pairs_ (a line each thread of j writes
    // and the thread of i reads, 49 bytes a pair, not 72 for every listed pair).
    std::vector<std::uint32_t> crossing_slot_, crossing_row_first_;
    std::vector<TermOnI> crossing_term_;
    // While the crossing pairs are listed, their histories and touch flags live
    // here, by place, and not in pair_history_ and pair_touching_: a crossing
    // pair sits at its row's end, next to the row's own pairs in the same
    // cache lines, which the thread of i writes in the same step (each such
    // line moved between the cores twice a step). return_crossing_history()
    // puts them back before anything else reads or changes the pair list.
    std::vector<double> crossing_history_;
    std::vector<std::uint8_t> crossing_touch_;
    // The motion of each row's sphere (crossing_[r].particle), which the thread
    // of i copies at the start of each contact stage, before the threads of j
    // read it (crossing_done_'s `copied`); and the row of each crossing pair, by
    // place. Read from its own arrays, each of these spheres' lines would be in
    // the other core's cache when the thread of i next wrote it, in its kick
    // and drift: about 650 such spheres in the bench's bed cost that thread 30
    // to 40 us a step.
    std::vector<SphereCopy> crossing_copy_;
    std::vector<std::uint32_t> crossing_row_of_;
    void list_crossing_pairs(int threads);
    std::size_t first_crossing_row(std::size_t a) const;  // the first row of a particle >= a
    // Copies range u's rows' spheres into crossing_copy_ unless a thread has
    // claimed them in this stage; with `wait`, returns once they are copied.
    void copy_crossing_spheres(const std::vector<std::size_t>& bounds, int u, std::uint64_t stage,
                               bool wait = false);
    void return_crossing_history();
    struct alignas(64) CrossingDone {  // a line each: the owner polls while the thread works
        std::atomic<std::uint64_t> stage{0};
        // Its rows' crossing_copy_: 2 stage once claimed, 2 stage + 1 once written.
        std::atomic<std::uint64_t> copied{0};
    };
    std::unique_ptr<CrossingDone[]> crossing_done_;
    int crossing_done_size_ = 0;
    std::uint64_t contact_stages_ = 0;  // calls of contact_forces(), the flags' token
    std::uint64_t prune_count_ = 0, crossing_listed_at_ = ~std::uint64_t{0};  // prune_pairs() calls
    std::vector<std::uint8_t> pair_touching_;  // 1 while the pair touches (or has history)
    // The pruned list: the listed pairs that can touch before the next prune,
    // in pair order, with compressed rows (particle a's are
    // [active_row_[a], active_row_[a + 1])).
    std::vector<std::uint32_t> active_, active_row_, previous_active_;
    // The i and j of each pair of a pruned list, by place (the whole list's
    // nbr_.i and nbr_.j when not pruned): the pair check reads them as a
    // stream, not through active_ (a load less per pair, and none of them
    // waits on another).
    std::vector<std::uint32_t> checked_i_, checked_j_;
    // The i and j of each checked pair, by its place k.
    const std::vector<std::uint32_t>& checked_i() const {
        return pruned_list_ ? checked_i_ : nbr_.i;
    }
    const std::vector<std::uint32_t>& checked_j() const {
        return pruned_list_ ? checked_j_ : nbr_.j;
    }
    // Like max_drift_, a bound on the largest move since the prune: the sum of
    // each step's largest move (dt times the largest speed), which needs no
    // second reference of places (24 bytes a particle more to read per step).
    double prune_drift_ = HUGE_VAL;
    std::vector<double> speed_of_;  // per thread, the largest squared (scaled) speed
    bool pruning() const { return prune_fraction < 1; }
    bool pruned_list_ = false;  // active_ is pruned (not every listed pair)
    std::uint64_t step_at_rebuild_ = 0, step_at_prune_ = 0;
    std::vector<SavedHistory> saved_;
    std::vector<double> saved_values_;
    bool history_saved_ = false;

    // Wall candidates per particle, compressed rows: (wall index, feature).
    std::vector<std::uint32_t> wall_row_;
    std::vector<std::uint32_t> wall_cand_wall_, wall_cand_feature_;
    // The particles with wall candidates, ascending: the contact stage visits
    // only these for the walls. Every other particle's wall_force_ is zero.
    std::vector<std::uint32_t> wall_particles_;
    void list_wall_particles(std::size_t from);  // lists again those from `from` on
    // Wall contact history: a pool of entries of wall_slots keys, normals and
    // histories each, one entry per particle with wall candidates (wall_entry_).
    static constexpr std::uint32_t no_wall_entry = 0xffffffffu;
    static constexpr std::uint64_t empty_slot = ~std::uint64_t{0};  // key of an unused slot
    std::vector<std::uint32_t> wall_entry_;
    void compact_wall_slots(const std::vector<std::uint32_t>& candidates);
    std::vector<std::uint64_t> wall_key_;
    std::vector<Vec3> wall_normal_;  // normal of each slot's contact at the last step
    std::vector<double> wall_history_;
    std::vector<Vec3> wall_force_;  // on each particle from the walls, in the last contact stage
    WallLoadTotals wall_loads_;
    void sum_wall_loads(int threads);  // the threads' loads of this stage into wall_loads_

    std::size_t ghost_begin_ = 0, ghosts_ = 0;  // ghosts are [ghost_begin_, +ghosts_)
    std::size_t owned_end() const { return ghosts_ == 0 ? particles.size() : ghost_begin_; }
    // The threads' ranges of the particles [0, n): the contact stage's while
    // they still fit the particles, else even ones.
    std::vector<std::size_t> particle_bounds(std::size_t n) const;
    struct ViewSaved {
        Decomposition* decomposition;
        std::size_t ghost_begin, ghosts, contacts, wall_contacts;
    } view_saved_{};

    std::vector<Vec3> x_at_rebuild_;
    // With margins by speed, each particle's (see skin_lookahead) and 1/margin^2;
    // empty without.
    std::vector<double> margin_, inv_margin2_;
    // The margins of the particles from `from` on (the others keep theirs):
    // from their speeds, or those of margins_to_load_ when a loaded state left them.
    void set_margins(std::size_t from);
    std::vector<double> margins_to_load_;
    bool lists_fresh_ = false;  // see lists_fresh()
    // How far particle a may drift before the next rebuild: its margin, or skin / 2.
    double margin_of(std::size_t a) const { return margin_.empty() ? 0.5 * skin : margin_[a]; }
    // m, the largest move since the rebuild (kick_drift); with margins, the
    // largest fraction of its margin a particle moved, times skin / 2.
    double max_drift_ = HUGE_VAL;
    std::vector<double> drift_of_;  // per thread
    // This step's contact stage also takes the next step's first half kick and
    // drift (set by advance() for that stage); it did (the next step skips its
    // kick_drift).
    bool drift_ahead_ = false, drifted_ahead_ = false;
    std::size_t n_at_rebuild_ = static_cast<std::size_t>(-1);
    bool forces_valid_ = false;
    std::uint64_t rebuilds_ = 0, appends_ = 0, prunes_ = 0, drifts_ahead_ = 0;
    // Particles with an id below this have forces from the last contact
    // evaluation (step(): an insertion or removal keeps them).
    std::uint32_t forces_known_below_ = 0;
    std::vector<Vec3> kept_force_, kept_torque_;
    std::size_t pp_contacts_ = 0, wall_touches_ = 0;
    std::array<double, stage_count> stage_seconds_{};
    double rebuild_seconds_ = 0;  // all rebuilds so far, each timed
};

}  // namespace sinterdem
