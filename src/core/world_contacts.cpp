// The World's contact stage (world.hpp): the pairs and wall contacts of each
// thread's range found, batched and handed to the contact laws, their terms
// summed in pair order, the crossing pairs between the threads' ranges, and
// the second half kick.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <numeric>
#include <thread>
#include <type_traits>

#include "core/pair_kinematics.hpp"
#include "core/thread_ranges.hpp"
#include "core/verlet.hpp"
#include "core/world.hpp"

namespace sinterdem {
namespace {

// Prefetches the lines of a[from, to).
void prefetch_lines(const double* a, std::size_t from, std::size_t to) {
    constexpr std::uintptr_t line = 64;
    const auto first = reinterpret_cast<std::uintptr_t>(a + from) & ~(line - 1);
    const auto end = reinterpret_cast<std::uintptr_t>(a + to);
    for (std::uintptr_t l = first; l < end; l += line)
        __builtin_prefetch(reinterpret_cast<const void*>(l));
}

// force += gravity / (1/m) for the particles [b0, b1), in a loop of its own on
// the raw arrays, so that it vectorises: inside the loop over the wall results,
// which does not, the three divisions per particle ran one at a time (perf
// annotate showed the loop's stores waiting on them).
void add_weight(Particles& p, const Vec3& gravity, std::size_t b0, std::size_t b1) {
    double* __restrict f = p.force.data()->data();
    const double* __restrict inv_mass = p.inv_mass.data();
    const double gx = gravity.x(), gy = gravity.y(), gz = gravity.z();
    for (std::size_t a = b0; a < b1; ++a) {
        const std::size_t k = 3 * a;
        f[k] = gx / inv_mass[a] + f[k];
        f[k + 1] = gy / inv_mass[a] + f[k + 1];
        f[k + 2] = gz / inv_mass[a] + f[k + 2];
    }
}

// The force of particle a from its pair sum, its weight and its wall force:
// (gravity / (1/m) + wall) + pairs, in that order.
Vec3 with_weight_and_walls(const Vec3& pairs, const Vec3& wall, const Vec3& gravity,
                           double inv_mass) {
    return {gravity.x() / inv_mass + wall.x() + pairs.x(),
            gravity.y() / inv_mass + wall.y() + pairs.y(),
            gravity.z() / inv_mass + wall.z() + pairs.z()};
}

}  // namespace

void World::contacts() {
    contact_forces(false, false);
}

void World::contacts_and_kick() {
    contact_forces(true, true);
}

void World::contact_forces(bool then_kick, bool advance_history) {
    auto& p = particles;
    const std::size_t n = p.size();
    const int nt = team(n);
    const StepContext ctx{dt};
    const std::size_t hp = pair_history_size();
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    if (scratch_.size() < static_cast<std::size_t>(nt))
        scratch_.resize(static_cast<std::size_t>(nt));
    for (int t = 0; t < nt; ++t) {
        ContactScratch& sc = scratch_[static_cast<std::size_t>(t)];
        sc.pair_contacts = sc.wall_contacts = 0;
        sc.deepest = {};
    }
    constexpr std::size_t prefetch_pairs = 16;
    const std::size_t kick_end = then_kick ? owned_end() : 0;
    // The next step's first half kick and drift, block by block after the
    // second half kick (see World::run): a block's forces are final then, and
    // no later pair of the stage reads its particles (see below).
    const bool drift_next = then_kick && drift_ahead_;
    const DriftMeasure ahead_measure = drift_measure();
    // Each thread's range is done in blocks of 2048 particles (see below), so
    // that a block's sums and second half kick find its spheres in cache (in
    // the bench's 17k bed, 5% faster than one block: 1024 gave the same, 4096
    // less). In a larger bed their state no longer fits in the cache at all,
    // and the pair check also prefetches its partners' state (see
    // reach_partners) and the wall path its lines: in the bench's bed of 1.1M
    // spheres 10 to 20% faster, in its 69k bed 6 to 10%, in its 17k bed 2.5%
    // slower, so a case below large_bed_from particles keeps the loops
    // without them.
    const bool far = n >= large_bed_from;
    constexpr std::size_t particles_per_block = 2048;
    // Every particle sums its pair forces in pair order, for any thread count
    // (the same bits on 1 and on N threads). A thread owns the pairs of its range
    // of particles i. A pair whose j lies in a later thread's range ("crossing")
    // is evaluated by the thread of j, before anything else: its term on j is
    // the first of j's sum (every pair with a lower i comes before j's own in
    // pair order), and its term on i, kept in crossing_term_, is the last of
    // i's (a row is sorted by j, so its crossing pairs are its end, and no later
    // row holds i). The thread of i adds those once its block's own pairs are
    // flushed, after the thread of j has published them (crossing_done_): no
    // barrier, and each core reads the other's particles only at the boundary.
    // (Before, a phase 0 shared the crossing pairs out by count, with a barrier
    // after it, and each core read and wrote the other's boundary particles:
    // on this project's 2-core virtual machine, a cache line written by the
    // other core took 200 ns or more to reach.)
    const std::vector<std::size_t>& bounds = contact_ranges(nt);
    // Which walls stand still in this step (the same for every contact).
    for (auto& w : walls_) w.still = w.wall->still();
    const std::uint64_t stage = ++contact_stages_;
    if (crossing_done_size_ < nt) {
        crossing_done_ = std::make_unique<CrossingDone[]>(static_cast<std::size_t>(nt));
        crossing_done_size_ = nt;
    }
    // The owner and partner of each checked pair, by its place.
    const std::uint32_t* const checked_owner = checked_i().data();
    const std::uint32_t* const checked_partner = checked_j().data();
    if (drift_next) start_drift_measure(nt, ahead_measure);
    const bool record_loads = record_wall_loads;  // a local: read once, not at every contact
    guarded_ranges_of(bounds, [&](Range r, int t) {
        // Per-thread buffers, kept between steps (no allocation in a step).
        ContactScratch& sc = scratch_[static_cast<std::size_t>(t)];
        // batches[0]: particle pairs; batches[1 + m]: wall contacts of law m.
        auto& batches = sc.batches;
        batches.resize(1 + models_.size());
        for (std::size_t k = 0; k < batches.size(); ++k) {
            batches[k].size = 0;
            batches[k].history_size = models_[k == 0 ? 0 : k - 1]->history_size();
        }
        auto& touches = sc.touches;
        auto& touch_wall = sc.touch_wall;
        auto& wall_results = sc.wall_results;  // one per wall contact, in order of detection
        auto& wall_first = sc.wall_first;
        if (record_loads) {
            sc.loads.assign(walls_.size(), WallLoad{});
            sc.feature_force.resize(walls_.size());
            for (std::size_t k = 0; k < walls_.size(); ++k)
                sc.feature_force[k].resize(walls_[k].wall->feature_count(), 0.0);
        }
        // In a bed too large for the cache, the partners below `reached` have
        // had their state prefetched (see reach_partners).
        std::size_t reached = r.begin;

        // Runs batch k's law and adds its terms. Pair batch 0 with `crossing`
        // holds crossing pairs: their terms on j are added, those on i kept for
        // the thread of i.
        auto flush = [&](std::size_t k, bool crossing = false) {
            ContactBatch& b = batches[k];
            if (b.size == 0) return;
            // Own pairs' lanes are complete (add_pairs), crossing pairs' raw.
            if (k == 0 && crossing) complete_pair_kinematics(b, 0, b.size);
            b.load_history();
            b.clear_results();
            models_[k == 0 ? 0 : k - 1]->apply(b, ctx);
            if (advance_history) b.store_history();
            // The arrays as locals (see detect_pairs): through p and nbr_, the
            // compiler loaded each data pointer again after every store (3% of
            // the settled bed's time).
            Vec3* const force = p.force.data();
            Vec3* const torque = p.torque.data();
            const std::uint32_t* const owner = checked_owner;
            const std::uint32_t* const partner = crossing ? nbr_.j.data() : checked_partner;
            const int size = b.size;
            if (k == 0 && !crossing) {
                // Add each pair's force to both particles now, in pair order.
                for (int c = 0; c < size; ++c) {
                    const std::uint32_t q = b.slot[static_cast<std::size_t>(c)];
                    const std::uint32_t i = owner[q], j = partner[q];
                    const Vec3 f = b.force.at(c);
                    force[i] += f;
                    torque[i] += b.torque_i.at(c);
                    force[j] -= f;
                    torque[j] += b.torque_j.at(c);
                }
            } else if (k == 0) {
                // The slot is the pair's place in crossing_pairs_.
                const std::uint32_t* const listed = crossing_pairs_.data();
                TermOnI* const term = crossing_term_.data();
                for (int c = 0; c < size; ++c) {
                    const std::uint32_t s = b.slot[static_cast<std::size_t>(c)];
                    const std::uint32_t j = partner[listed[s]];
                    force[j] -= b.force.at(c);
                    torque[j] += b.torque_j.at(c);
                    term[s] = {b.force.at(c), b.torque_i.at(c)};
                }
            } else {
                TermOnI* const results = wall_results.data();
                for (int c = 0; c < size; ++c)
                    results[b.slot[static_cast<std::size_t>(c)]] = {b.force.at(c),
                                                                    b.torque_i.at(c)};
            }
            (k == 0 ? sc.pair_contacts : sc.wall_contacts) += static_cast<std::size_t>(b.size);
            b.size = 0;
        };

        // Adds the pairs at [k0, k1) of a list of listed pairs (the pruned list,
        // or a thread's crossing pairs) that touch to the batch, in two passes over a chunk
        // of 32 pairs: the first finds the touching pairs without a branch on it (half the
        // listed pairs of a bed touch, so such a branch is mispredicted half the time), the
        // second fills their lanes. The chunks run across rows (each pair reads its own i): a
        // loop over a row's four or five pairs ended in a mispredicted branch per row. Inlined:
        // as a call per pair it cost a tenth of the time of the settled bed.
        auto detect_pairs = [&](auto far_tag, auto crossing_tag, std::uint32_t k0, std::uint32_t k1)
            __attribute__((always_inline)) {
            constexpr bool far_prefetch = decltype(far_tag)::value;
            // The checked pairs k of this range, whose i and j are by place (see
            // checked_i_: without the index's loads), or the crossing pairs of
            // this thread's j, by their index q in the list: a touching one's slot
            // is its place k in crossing_pairs_, where its terms and touch go.
            constexpr bool crossing = decltype(crossing_tag)::value;
            // Locals, not references: a store of a byte (the touching flag) may
            // alias anything, so the compiler would otherwise load every captured
            // value and every vector's data pointer again after each one.
            const std::size_t h = hp;
            // A pair enters the batch within this distance of touching
            // (contact_reach: 0 unless a term acts across a gap).
            const double gap_reach = reach_;
            // The prefetches stay within [k0, k1): past it lie a row's crossing
            // pairs or another thread's, whose lines a prefetch would pull into
            // this core (their partners' places, which the other core writes in
            // its drift, and their histories, with the intent to write).
            const std::size_t prefetch_end = k1 > prefetch_pairs ? k1 - prefetch_pairs : 0;
            constexpr std::uint32_t chunk = 32;
            std::array<std::uint32_t, chunk + 8> touching;  // room for a whole group's store
            const std::uint32_t* const checked = crossing_pairs_.data();
            const std::uint32_t* const owner = crossing ? nbr_.i.data() : checked_owner;
            const std::uint32_t* const partner = crossing ? nbr_.j.data() : checked_partner;
            const Vec3* const x = p.x.data();
            const double* const xyz = x->data();  // x, y, z of one particle after another
            const double* const vel = p.v.data()->data();
            const double* const spin = p.omega.data()->data();
            const double* const radius = p.radius.data();
            const double* const inv_mass = p.inv_mass.data();
            const double* const inv_inertia = p.inv_inertia.data();
            // A pair's history and flag are by its place k: in active_ (see
            // pair_history_), or for a crossing pair in crossing_pairs_.
            double* const history = crossing ? crossing_history_.data() : pair_history_.data();
            std::uint8_t* const was_touching =
                crossing ? crossing_touch_.data() : pair_touching_.data();
            const SphereArrays arrays{x, p.v.data(), p.omega.data(), radius, inv_mass, inv_inertia};
            const SphereCopy* const copy = crossing_copy_.data();
            const TermOnI* const term_of_i = crossing_term_.data();
            const std::uint32_t* const row_of = crossing_row_of_.data();
            // The history of the pairs `prefetch_pairs` after checked pair k, and
            // what else the hardware does not fetch in time.
            auto prefetch_ahead = [&](std::uint32_t k) __attribute__((always_inline)) {
                __builtin_prefetch(history + (k + prefetch_pairs) * h, 1);
                // A crossing pair's i is the other thread's copy, in the
                // other core's cache: fetched ahead too.
                if constexpr (crossing) {
                    const std::size_t q_ahead = checked[k + prefetch_pairs];
                    const char* const c_ahead =
                        reinterpret_cast<const char*>(copy + row_of[k + prefetch_pairs]);
                    __builtin_prefetch(c_ahead);
                    __builtin_prefetch(c_ahead + sizeof(SphereCopy) - 1);
                    const std::size_t a_ahead = owner[q_ahead];
                    // Its term on i, which the thread of i read last stage
                    // (see copy_crossing_spheres).
                    __builtin_prefetch(term_of_i + k + prefetch_pairs, 1);
                    __builtin_prefetch(radius + a_ahead);
                    __builtin_prefetch(inv_mass + a_ahead);
                    __builtin_prefetch(inv_inertia + a_ahead);
                }
            };
            // In a bed too large for the cache (large_bed_from), the state of
            // the partners of the own pairs [u0, u1) not reached before,
            // prefetched a chunk ahead of their lanes: a particle's state is
            // first read as the partner of one in the slice of cells before
            // its own, a slice's spheres ahead of the pairs' owners, where it
            // is out of cache. The farthest partner of the pairs so far moves
            // along that front in order, so the lines between it and the last
            // one are the next to be needed: a prefetch per line, not one per
            // pair (six a pair, most of them for lines already in cache).
            auto reach_partners = [&](std::uint32_t u0, std::uint32_t u1)
                __attribute__((always_inline)) {
                std::uint32_t farthest = 0;
                for (std::uint32_t u = u0; u < u1; ++u) farthest = std::max(farthest, partner[u]);
                const std::size_t end = std::size_t{farthest} + 1;
                if (end <= reached) return;
                // After a jump (a range's first chunk), the last spheres only.
                constexpr std::size_t most = 512;
                const std::size_t from = std::max(reached, end > most ? end - most : 0);
                prefetch_lines(xyz, 3 * from, 3 * end);
                prefetch_lines(vel, 3 * from, 3 * end);
                prefetch_lines(spin, 3 * from, 3 * end);
                prefetch_lines(radius, from, end);
                prefetch_lines(inv_mass, from, end);
                prefetch_lines(inv_inertia, from, end);
                reached = end;
            };
            for (std::uint32_t from = k0; from < k1; from += chunk) {
                const std::uint32_t to = std::min(k1, from + chunk);
                int n_touching = 0;
                if constexpr (far_prefetch && !crossing)
                    reach_partners(to, std::min(k1, to + chunk));
                {  // k: the pair checked
                    std::uint32_t k = from;
#if SINTERDEM_LANES_AVX512
                    // Own pairs eight at a time (the scalar loop below does the
                    // rest, and the crossing pairs, whose i is a copy): the same
                    // comparison, the same touching list in the same order, the
                    // same flags and the same prefetches.
                    if constexpr (!crossing) {
                        for (; k + 8 <= to; k += 8) {
                            const __mmask8 touch = lanes_avx512::touching_of_eight(
                                arrays, owner + k, partner + k, gap_reach);
                            n_touching +=
                                lanes_avx512::list_touching(touching.data() + n_touching, k, touch);
                            for (std::uint32_t u = k; u < k + 8 && u < prefetch_end; ++u)
                                prefetch_ahead(u);
                            lanes_avx512::update_touch_flags(was_touching + k, touch,
                                                             history + std::size_t{k} * h, h);
                        }
                    }
#endif
                    for (; k < to; ++k) {
                        const std::uint32_t q = crossing ? checked[k] : k;
                        const std::uint32_t a = owner[q], b = partner[q];
                        // A crossing pair's i: its place from the copy.
                        const double* const xa =
                            crossing ? copy[row_of[k]].x.data() : xyz + 3 * std::size_t{a};
                        const double reach = radius[a] + radius[b] + gap_reach;
                        const double* const xb = xyz + 3 * std::size_t{b};
                        const double dx = xa[0] - xb[0], dy = xa[1] - xb[1], dz = xa[2] - xb[2];
                        const bool touch = !(dx * dx + dy * dy + dz * dz >= reach * reach);
                        touching[static_cast<std::size_t>(n_touching)] = k;
                        n_touching += touch;
                        if (k < prefetch_end) prefetch_ahead(k);
                        // The contact ended: clear its history once. One branch on both
                        // flags, rarely taken: `was_touching[q] && !touch` branched on the
                        // flag alone, which is one for half the pairs in no order a
                        // predictor learns.
                        const unsigned ended = was_touching[k] & static_cast<unsigned>(!touch);
                        if (ended) std::fill_n(history + std::size_t{k} * h, h, 0.0);
                        was_touching[k] = touch;
                    }
                }
                // The touching pairs fill the batch's lanes in runs up to its
                // capacity, each run a loop with its lane index local and no test
                // for a full batch (see set_slot: through add(), 4% of the settled
                // bed's time went to loading the batch's size again per pair).
                ContactBatch& bt = batches[0];
                for (int m = 0; m < n_touching;) {
                    const int c0 = bt.size, run = std::min(n_touching - m, bt.capacity - c0);
                    if constexpr (crossing) {
                        for (int e = 0; e < run; ++e) {
                            const std::uint32_t k = touching[static_cast<std::size_t>(m + e)];
                            const std::uint32_t q = checked[k];
                            const int c = c0 + e;
                            // A crossing pair's results go by its place in crossing_pairs_.
                            bt.set_slot(c, k, history + std::size_t{k} * h);
                            add_pair_state(bt, c, copy[row_of[k]], arrays, owner[q], partner[q]);
                        }
                    } else {
                        // Their slots and spheres' state, eight pairs at a time.
                        add_pairs(bt, c0, run, arrays, owner, partner, &touching[m], history, h);
                    }
                    bt.size = c0 + run;
                    m += run;
                    if (bt.full()) flush(0, crossing);
                }
            }
        };

        // The loop for the case's size, chosen once (a branch in it cost 2%).
        // The pairs [k0, k1) of the pruned list (or of every listed pair).
        auto detect = [&](std::uint32_t k0, std::uint32_t k1) {
            constexpr std::false_type own;
            if (far)
                detect_pairs(std::true_type{}, own, k0, k1);
            else
                detect_pairs(std::false_type{}, own, k0, k1);
        };
        auto detect_crossing = [&](std::uint32_t k0, std::uint32_t k1) {
            constexpr std::true_type yes;
            if (far)
                detect_pairs(yes, yes, k0, k1);
            else
                detect_pairs(std::false_type{}, yes, k0, k1);
        };

        const auto started = std::chrono::steady_clock::now();
        // The first of this range's rows with crossing pairs, an index into crossing_.
        const std::size_t first_row = first_crossing_row(r.begin);
        // Their spheres' state, for the threads of their j (see crossing_copy_),
        // copied before this thread's kicks and drift change it, by this thread
        // or by the one that claimed the copy first.
        copy_crossing_spheres(bounds, t, stage, true);
        // The pair terms are summed in the particle's force and torque
        // themselves, which sum_forces() then completes (a separate array of
        // pair sums was 48 bytes more per particle to carry through the cache).
        // They are zeroed up to `zeroed`, ahead of the pairs that add to them:
        // each block's own particles and its pairs' partners before the block
        // (a pass over the whole range first, in a bed of a million spheres,
        // wrote them out to memory and the blocks read them back). A range
        // with crossing pairs, whose partners lie anywhere in it, zeroes it all.
        std::size_t zeroed = r.begin;
        auto zero_sums_to = [&](std::size_t end) {
            if (end <= zeroed) return;
            std::fill(p.force.begin() + zeroed, p.force.begin() + end, Vec3::Zero());
            std::fill(p.torque.begin() + zeroed, p.torque.begin() + end, Vec3::Zero());
            zeroed = end;
        };
        // Zeroes the sums that the pairs of particles [b0, b1) add to, up to
        // their farthest partner; nothing where the whole range was zeroed
        // first. (The largest partner of the block's pairs, one reduction over
        // their contiguous partners that vectorises: a loop over the rows for
        // each one's last partner took a branch and a scattered load a row.)
        auto zero_sums_of_block = [&](std::size_t b0, std::size_t b1) {
            if (zeroed == r.end) return;
            std::uint32_t farthest = 0;
            for (std::uint32_t k = active_row_[b0]; k < active_row_[b1]; ++k)
                farthest = std::max(farthest, checked_partner[k]);
            zero_sums_to(std::min(std::max(b1, std::size_t{farthest} + 1), r.end));
        };
        // The terms of this thread's crossing pairs on their i, for the rows
        // crossing_[from, to), once the later threads have published them; a
        // row's are the last terms of its particle.
        bool published = false;
        auto add_crossing = [&](std::size_t from, std::size_t to) {
            if (from == to) return;
            for (int u = t + 1; !published && u < nt; ++u)
                while (crossing_done_[static_cast<std::size_t>(u)].stage.load(
                           std::memory_order_acquire) != stage)
                    std::this_thread::yield();
            published = true;
            for (std::size_t c = from; c < to; ++c) {
                const std::size_t a = crossing_[c].particle;
                for (std::uint32_t m = crossing_row_first_[c]; m < crossing_row_first_[c + 1];
                     ++m) {
                    const std::uint32_t s = crossing_slot_[m];
                    if (!crossing_touch_[s]) continue;
                    p.force[a] += crossing_term_[s].force;
                    p.torque[a] += crossing_term_[s].torque;
                }
            }
        };
        // The wall contacts of the particles wall_particles_[c0, c1) (those with
        // wall candidates), into their batches; their results are kept in
        // wall_results, one run per particle from wall_first. (In the settled
        // bed 2366 of 17,251 spheres have candidates: a loop over every sphere,
        // with a branch on its candidates, and another for the sums, cost 5% of
        // its time.)
        // Inlined at both of its calls (see below): as a call, the bed ran 1.5%
        // slower on one thread.
        auto wall_contacts = [&](std::size_t c0, std::size_t c1) __attribute__((always_inline)) {
            wall_results.clear();
            sc.wall_result_wall.clear();
            sc.wall_result_normal.clear();
            sc.wall_result_feature.clear();
            wall_first.assign(c1 - c0 + 1, 0);
            // Particle a's candidates are grouped by wall: the end of the group
            // that starts at k.
            auto group_end = [&](std::size_t a, std::uint32_t k) {
                std::uint32_t e = k;
                while (e < wall_row_[a + 1] && wall_cand_wall_[e] == wall_cand_wall_[k]) ++e;
                return e;
            };
            auto group = [&](std::uint32_t k, std::uint32_t e) {
                return std::span<const std::uint32_t>(&wall_cand_feature_[k], e - k);
            };
            constexpr std::size_t wall_ahead = 8;  // particles
            for (std::size_t m = c0; m < c1; ++m) {
                // The candidates of the particle `wall_ahead` later on its first
                // wall (most have one). In a bed too large for the cache, the
                // lines that lead to them and to its wall history too, the
                // first of them twice as far ahead: wall_row_ and wall_entry_
                // are by particle, and out of cache there, so each step of
                // that chain waited on memory (in the bench's 1.1M bed, 71 to
                // 73 against 74 to 77 ns per particle-step; the 17k bed keeps
                // its loop, where they are in cache).
                if (far && m + 2 * wall_ahead < c1) {
                    const std::size_t later = wall_particles_[m + 2 * wall_ahead];
                    __builtin_prefetch(&wall_row_[later]);
                    __builtin_prefetch(&wall_entry_[later]);
                }
                if (m + wall_ahead < c1) {
                    const std::size_t ahead = wall_particles_[m + wall_ahead];
                    const std::uint32_t k = wall_row_[ahead];
                    if (far) {
                        __builtin_prefetch(&wall_cand_wall_[k]);
                        const std::size_t e = wall_entry_[ahead];
                        __builtin_prefetch(&wall_key_[e * wall_slots], 1);
                        __builtin_prefetch(wall_history_.data() + e * wall_slots * hw, 1);
                    }
                    walls_[wall_cand_wall_[k]].wall->prefetch(group(k, group_end(ahead, k)));
                }
                const std::size_t a = wall_particles_[m];
                const Vec3 &xa = p.x[a], &va = p.v[a], &wa = p.omega[a];
                const double ra = p.radius[a];
                // The wall sees the sphere as large as its reach (contact_reach);
                // its overlaps are then the true ones plus the reach.
                const double ra_reach = ra + reach_;
                touches.clear();
                touch_wall.clear();
                for (std::uint32_t k = wall_row_[a]; k < wall_row_[a + 1];) {
                    const std::uint32_t w = wall_cand_wall_[k], e = group_end(a, k);
                    walls_[w].wall->touches(xa, ra_reach, group(k, e), touches);
                    touch_wall.resize(touches.size(), static_cast<int>(w));
                    k = e;
                }
                std::array<int, max_touches> slot_of;  // set for every touch
                match_wall_slots(a, touches, touch_wall, hw, slot_of);
                double* hist = wall_history_.data() + std::size_t{wall_entry_[a]} * wall_slots * hw;
                wall_first[m - c0] = static_cast<std::uint32_t>(wall_results.size());
                for (std::size_t k = 0; k < touches.size(); ++k) {
                    const WallTouch& tw = touches[k];
                    const WallEntry& we = walls_[static_cast<std::size_t>(touch_wall[k])];
                    const std::size_t bi = 1 + static_cast<std::size_t>(we.model_index);
                    ContactBatch& bt = batches[bi];
                    const int c = bt.add(static_cast<std::uint32_t>(wall_results.size()),
                                         hist + static_cast<std::size_t>(slot_of[k]) * hw);
                    wall_results.emplace_back();
                    if (record_loads) {
                        sc.wall_result_wall.push_back(static_cast<std::uint32_t>(touch_wall[k]));
                        sc.wall_result_normal.push_back(tw.normal);
                        sc.wall_result_feature.push_back(tw.feature);
                    }
                    const double overlap = tw.overlap - reach_;
                    if (auto& d = sc.deepest; overlap > d.fraction * ra)
                        d = {overlap / ra, a, touch_wall[k], xa};
                    const double arm_i = ra - overlap;
                    Vec3 v_rel = va - arm_i * wa.cross(tw.normal);
                    if (!we.still) v_rel -= we.wall->velocity_at(tw.point);
                    const double vn = v_rel.dot(tw.normal);
                    bt.normal.set(c, tw.normal);
                    bt.overlap[c] = overlap;
                    bt.arm_i[c] = arm_i;
                    bt.arm_j[c] = 0;
                    bt.overlap_rate[c] = -vn;
                    bt.v_tangential.set(c, v_rel - vn * tw.normal);
                    bt.omega_relative.set(c, wa);
                    bt.r_eff[c] = ra;
                    bt.inv_mass_sum[c] = p.inv_mass[a];
                    bt.inv_inertia_sum[c] = p.inv_inertia[a];
                    if (bt.full()) flush(bi);
                }
            }
            wall_first[c1 - c0] = static_cast<std::uint32_t>(wall_results.size());
        };
        // The forces and torques of the particles [b0, b1), once their pairs and
        // wall contacts (of wall_particles_[c0, c1)) are all flushed: gravity,
        // the walls and the pairs. Every pair term of a particle in this range
        // was added by this thread (see above), so the sum is complete here,
        // without another pass of the team. The particles without wall
        // candidates have no wall force (see build_wall_candidates), and the
        // others' are added to their pair sums, kept aside, in a loop of their
        // own: a pass that added wall_force_ to every particle read 24 bytes a
        // particle more, out of cache in a large bed (0.5 ns per particle-step
        // of the bench's 1.1M bed, perf), for the 11% of its spheres that
        // have candidates.
        auto sum_forces = [&](std::size_t b0, std::size_t b1, std::size_t c0, std::size_t c1) {
            auto& pairs_of = sc.wall_particle_pairs;
            pairs_of.resize(c1 - c0);
            for (std::size_t m = c0; m < c1; ++m) {
                const std::size_t a = wall_particles_[m];
                Vec3 f = Vec3::Zero(), tq = Vec3::Zero();
                for (std::uint32_t k = wall_first[m - c0]; k < wall_first[m - c0 + 1]; ++k) {
                    f += wall_results[k].force;
                    tq += wall_results[k].torque;
                }
                wall_force_[a] = f;
                // A ghost's contacts are its owner rank's to count.
                if (record_loads && a < owned_end())
                    for (std::uint32_t k = wall_first[m - c0]; k < wall_first[m - c0 + 1]; ++k) {
                        const std::uint32_t wk = sc.wall_result_wall[k];
                        sc.loads[wk].add_reaction(p.x[a], sc.wall_result_normal[k],
                                                  wall_results[k].force, wall_results[k].torque);
                        auto& forces = sc.feature_force[wk];
                        const std::uint32_t feature = sc.wall_result_feature[k];
                        if (feature < forces.size())
                            forces[feature] += wall_results[k].force.dot(sc.wall_result_normal[k]);
                    }
                p.torque[a] = tq + p.torque[a];
                pairs_of[m - c0] = p.force[a];
            }
            add_weight(p, gravity, b0, b1);
            for (std::size_t m = c0; m < c1; ++m) {
                const std::size_t a = wall_particles_[m];
                p.force[a] =
                    with_weight_and_walls(pairs_of[m - c0], wall_force_[a], gravity, p.inv_mass[a]);
            }
        };
        // The range in blocks of particles, each done whole while its particles
        // are in cache (in a bed of a million spheres, a pass over the range for
        // the walls and one for the sums read them from memory again): the
        // block's pairs, its wall contacts, then its sums. Once a block's pairs
        // are flushed, each of its particles has all its pair terms: a pair is in
        // the row of its lower index, in this block or an earlier one.
        std::size_t row = first_row;
        // The range's first particle with wall candidates, an index into wall_particles_.
        std::size_t c1 = static_cast<std::size_t>(
            std::lower_bound(wall_particles_.begin(), wall_particles_.end(), r.begin) -
            wall_particles_.begin());
        // The end in wall_particles_ of the block that ends at particle b1.
        auto walls_end = [&](std::size_t c, std::size_t b1) {
            while (c < wall_particles_.size() && wall_particles_[c] < b1) ++c;
            return c;
        };
        // A range with crossing pairs does its first block's wall contacts
        // before them: they read nothing those write (their results are summed
        // in sum_forces), and the crossing pairs would otherwise start by
        // waiting for the copies of the earlier ranges' spheres (in the bench's
        // bed on 2 threads, thread 1 waited 13 us a step for thread 0's copy).
        // The other ranges keep them after their pairs, as before.
        const bool crossing_here = crossing_split_[static_cast<std::size_t>(t)] <
                                   crossing_split_[static_cast<std::size_t>(t) + 1];
        const std::size_t first_walls_end =
            walls_end(c1, std::min(r.end, r.begin + particles_per_block));
        {
            // Published on the way out even if the detection throws, so that no
            // thread waits on this one forever (the error is rethrown after the team).
            struct Publish {
                std::atomic<std::uint64_t>& flag;
                std::uint64_t stage;
                ~Publish() { flag.store(stage, std::memory_order_release); }
            } publish{crossing_done_[static_cast<std::size_t>(t)].stage, stage};
            if (crossing_here) {
                zero_sums_to(r.end);
                wall_contacts(c1, first_walls_end);
                // The copies of the earlier ranges' spheres that its crossing pairs read.
                for (int u = 0; u < t; ++u) copy_crossing_spheres(bounds, u, stage, true);
            }
            detect_crossing(
                static_cast<std::uint32_t>(crossing_split_[static_cast<std::size_t>(t)]),
                static_cast<std::uint32_t>(crossing_split_[static_cast<std::size_t>(t) + 1]));
            flush(0, true);
        }
        for (std::size_t b0 = r.begin; b0 < r.end; b0 += particles_per_block) {
            const std::size_t b1 = std::min(r.end, b0 + particles_per_block);
            const std::size_t c0 = c1;
            c1 = b0 == r.begin ? first_walls_end : walls_end(c1, b1);
            // The block's own pairs, in pair order, in stretches between the rows'
            // crossing pairs (at a row's end; none on one thread). Once the batches
            // are flushed, the crossing terms are added: a pair after a row in
            // pair order cannot involve its particle a (it lies in the row of
            // some b > a, and its partner comes after b), so they are still the
            // last of a's terms.
            zero_sums_of_block(b0, b1);
            const std::size_t block_rows = row;
            std::uint32_t from = active_row_[b0];
            for (; row < crossing_.size() && crossing_[row].particle < b1; ++row) {
                const CrossingRow& c = crossing_[row];
                detect(from, first_active(c.particle, c.first));
                from = active_row_[c.particle + 1];
            }
            detect(from, active_row_[b1]);
            if (b0 != r.begin || !crossing_here) wall_contacts(c0, c1);
            for (std::size_t k = 0; k < batches.size(); ++k) flush(k);
            add_crossing(block_rows, row);
            sum_forces(b0, b1, c0, c1);
            // The block's forces are complete and no later pair reads its
            // particles (a pair's partner comes after its owner), so the block
            // takes its second half kick now, its velocities still in cache. A
            // ghost is kicked by its owner's rank.
            if (b0 < kick_end) {
                const std::size_t e = std::min(b1, kick_end);
                // With drift_next, the next step's first half kick too.
                half_kick(p, b0, e, 0.5 * dt, drift_next ? 2 : 1);
                // The range's largest drift and speed, as in kick_drift.
                if (drift_next)
                    drift_and_measure(ahead_measure, b0, e, drift_of_[static_cast<std::size_t>(t)],
                                      speed_of_[static_cast<std::size_t>(t)]);
            }
        }
        if (nt > 1)
            balance_.record(
                t, split_work_[static_cast<std::size_t>(t)],
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
    });
    if (nt > 1 && balance_.update()) split_stale_ = true;
    deepest_wall_ = {};
    pp_contacts_ = 0;
    wall_touches_ = 0;
    for (int t = 0; t < nt; ++t) {
        const ContactScratch& sc = scratch_[static_cast<std::size_t>(t)];
        if (sc.deepest.fraction > deepest_wall_.fraction) deepest_wall_ = sc.deepest;
        pp_contacts_ += sc.pair_contacts;
        wall_touches_ += sc.wall_contacts;
    }
    if (record_wall_loads) sum_wall_loads(nt);
    if (drift_next) {
        take_drift_measure();
        ++drifts_ahead_;
    }
    forces_valid_ = true;
    forces_known_below_ = p.next_id();
}

void World::sum_wall_loads(int nt) {
    auto& t = wall_loads_;
    t.last.assign(walls_.size(), WallLoad{});
    t.sum.resize(walls_.size());
    for (int k = 0; k < nt; ++k)
        for (std::size_t w = 0; w < walls_.size(); ++w)
            t.last[w] += scratch_[static_cast<std::size_t>(k)].loads[w];
    for (std::size_t w = 0; w < walls_.size(); ++w) t.sum[w] += t.last[w];
    ++t.steps;
}

std::vector<double> World::wall_feature_forces(int k) const {
    const auto w = static_cast<std::size_t>(k);
    std::vector<double> out(walls_[w].wall->feature_count(), 0.0);
    for (const auto& sc : scratch_)
        if (w < sc.feature_force.size())
            for (std::size_t f = 0; f < out.size() && f < sc.feature_force[w].size(); ++f)
                out[f] += sc.feature_force[w][f];
    return out;
}

std::uint32_t World::first_crossing(std::size_t a, std::size_t end) const {
    return static_cast<std::uint32_t>(std::lower_bound(nbr_.j.begin() + nbr_.row[a],
                                                       nbr_.j.begin() + nbr_.row[a + 1],
                                                       static_cast<std::uint32_t>(end)) -
                                      nbr_.j.begin());
}

const std::vector<std::size_t>& World::contact_ranges(int nt) {
    const std::size_t n = particles.size();
    if (balance_.threads() != nt) {
        if (contact_shares.size() == static_cast<std::size_t>(nt))
            balance_.set(contact_shares, false);
        else
            balance_.reset(nt);
        split_stale_ = true;
    }
    if (split_.size() == static_cast<std::size_t>(nt) + 1 && split_.back() == n &&
        split_rebuild_ == rebuilds_ && !split_stale_) {
        if (crossing_listed_at_ != prune_count_) list_crossing_pairs(nt);
        return split_;
    }
    split_stale_ = false;
    // Equal work, not equal counts: a particle costs its listed pairs, and a
    // wall candidate about four (the closest point and the history slots); a
    // bed's floor layer may lie all in one thread's share of the order. Any
    // split gives the same bits (see contacts()).
    constexpr double per_wall_candidate = 4;
    std::vector<double> work(n + 1, 0.0);
    for (std::size_t a = 0; a < n; ++a)
        work[a + 1] = work[a] + 1 + (nbr_.row[a + 1] - nbr_.row[a]) +
                      per_wall_candidate * (wall_row_[a + 1] - wall_row_[a]);
    split_.assign(static_cast<std::size_t>(nt) + 1, n);
    split_[0] = 0;
    for (int t = 1; t < nt; ++t) {
        const double target = work[n] * balance_.share_before(t);
        split_[static_cast<std::size_t>(t)] = static_cast<std::size_t>(
            std::lower_bound(work.begin(), work.end(), target) - work.begin());
    }
    split_work_.resize(static_cast<std::size_t>(nt));
    for (std::size_t t = 0; t < split_work_.size(); ++t)
        split_work_[t] = work[split_[t + 1]] - work[split_[t]];
    split_rebuild_ = rebuilds_;
    // The rows with crossing pairs (those whose j lies in a later thread's range).
    crossing_.clear();
    for (int t = 0; t + 1 < nt; ++t) {
        const std::size_t end = split_[static_cast<std::size_t>(t) + 1];
        for (std::size_t a = split_[static_cast<std::size_t>(t)]; a < end; ++a) {
            const std::uint32_t first = first_crossing(a, end);
            if (first != nbr_.row[a + 1])
                crossing_.push_back({static_cast<std::uint32_t>(a), first});
        }
    }
    list_crossing_pairs(nt);
    return split_;
}

std::size_t World::first_crossing_row(std::size_t a) const {
    return static_cast<std::size_t>(
        std::lower_bound(crossing_.begin(), crossing_.end(), a,
                         [](const CrossingRow& c, std::size_t b) { return c.particle < b; }) -
        crossing_.begin());
}

// Range u's rows are copied once per stage, by whichever thread claims them
// first: range u's own thread at its start, or a thread that needs them and
// finds them unclaimed (in a team smaller than its ranges, a thread runs the
// later ranges first, and range u may not have started). The copy is the same
// either way; only its cost moves.
void World::copy_crossing_spheres(const std::vector<std::size_t>& bounds, int u,
                                  std::uint64_t stage, bool wait) {
    std::atomic<std::uint64_t>& state = crossing_done_[static_cast<std::size_t>(u)].copied;
    const std::uint64_t claimed = 2 * stage, done = 2 * stage + 1;
    std::uint64_t seen = state.load(std::memory_order_acquire);
    while (seen < claimed)
        if (state.compare_exchange_weak(seen, claimed, std::memory_order_acquire)) {
            const auto& p = particles;
            const std::size_t end = bounds[static_cast<std::size_t>(u) + 1];
            const std::size_t first = first_crossing_row(bounds[static_cast<std::size_t>(u)]);
            std::size_t last = first;
            while (last < crossing_.size() && crossing_[last].particle < end) ++last;
            // The copy's lines were read by the other core in the last stage, so
            // each store waits for that copy of its line to be given up; asked
            // for ahead, many lines come at once (the copy took 13 us a step in
            // the bench's bed on 2 threads, 8.5 us with the prefetch).
            constexpr std::size_t ahead = 32;  // rows
            for (std::size_t c = first; c < last; ++c) {
                if (c + ahead < last) {
                    const char* const line =
                        reinterpret_cast<const char*>(&crossing_copy_[c + ahead]);
                    __builtin_prefetch(line, 1);
                    __builtin_prefetch(line + sizeof(SphereCopy) - 1, 1);
                }
                const std::size_t a = crossing_[c].particle;
                crossing_copy_[c] = {p.x[a], p.v[a], p.omega[a]};
            }
            state.store(done, std::memory_order_release);
            return;
        }
    if (wait)
        while (state.load(std::memory_order_acquire) != done) std::this_thread::yield();
}

void World::list_crossing_pairs(int nt) {
    return_crossing_history();
    // The crossing pairs that the pruned list checks, grouped by the thread
    // whose range holds their j, each group in pair order (a stable counting
    // sort). They are all in rows of the ranges before the last.
    std::vector<std::uint32_t> listed, listed_place;
    crossing_row_first_.clear();
    for (const CrossingRow& c : crossing_) {
        crossing_row_first_.push_back(static_cast<std::uint32_t>(listed.size()));
        for (std::uint32_t k = first_active(c.particle, c.first); k < active_row_[c.particle + 1];
             ++k) {
            listed.push_back(active_[k]);
            listed_place.push_back(k);
        }
    }
    crossing_row_first_.push_back(static_cast<std::uint32_t>(listed.size()));
    auto thread_of_j = [&](std::uint32_t q) {
        return static_cast<std::size_t>(
            std::upper_bound(split_.begin(), split_.end(), std::size_t{nbr_.j[q]}) -
            split_.begin() - 1);
    };
    crossing_split_.assign(static_cast<std::size_t>(nt) + 1, 0);
    for (const std::uint32_t q : listed) ++crossing_split_[thread_of_j(q) + 1];
    std::partial_sum(crossing_split_.begin(), crossing_split_.end(), crossing_split_.begin());
    crossing_pairs_.resize(listed.size());
    crossing_place_.resize(listed.size());
    crossing_slot_.resize(listed.size());
    std::vector<std::size_t> next(crossing_split_.begin(), crossing_split_.end() - 1);
    for (std::size_t m = 0; m < listed.size(); ++m) {
        const std::size_t s = next[thread_of_j(listed[m])]++;
        crossing_pairs_[s] = listed[m];
        crossing_place_[s] = listed_place[m];
        crossing_slot_[m] = static_cast<std::uint32_t>(s);
    }
    crossing_row_of_.resize(listed.size());
    for (std::size_t c = 0; c < crossing_.size(); ++c)
        for (std::uint32_t m = crossing_row_first_[c]; m < crossing_row_first_[c + 1]; ++m)
            crossing_row_of_[crossing_slot_[m]] = static_cast<std::uint32_t>(c);
    crossing_copy_.resize(crossing_.size());
    crossing_term_.resize(listed.size());
    const std::size_t h = pair_history_size();
    crossing_history_.resize(listed.size() * h);
    crossing_touch_.resize(listed.size());
    for (std::size_t s = 0; s < listed.size(); ++s) {
        const std::size_t k = crossing_place_[s];
        std::copy_n(pair_history_.begin() + static_cast<std::ptrdiff_t>(k * h), h,
                    crossing_history_.begin() + static_cast<std::ptrdiff_t>(s * h));
        crossing_touch_[s] = pair_touching_[k];
    }
    crossing_listed_at_ = prune_count_;
}

void World::return_crossing_history() {
    const std::size_t h = pair_history_size();
    for (std::size_t s = 0; s < crossing_pairs_.size(); ++s) {
        const std::size_t k = crossing_place_[s];
        std::copy_n(crossing_history_.begin() + static_cast<std::ptrdiff_t>(s * h), h,
                    pair_history_.begin() + static_cast<std::ptrdiff_t>(k * h));
        pair_touching_[k] = crossing_touch_[s];
    }
    crossing_pairs_.clear();
    crossing_place_.clear();
    crossing_row_of_.clear();
    crossing_history_.clear();
    crossing_touch_.clear();
    crossing_split_.clear();
    crossing_listed_at_ = ~std::uint64_t{0};  // listed again by the next contact stage
}

}  // namespace sinterdem
