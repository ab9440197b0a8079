#include "core/world.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <numeric>
#include <sstream>
#include <thread>
#include <type_traits>

#include "core/error.hpp"
#include "core/key_index.hpp"
#include "core/pair_kinematics.hpp"
#include "core/parallel.hpp"
#include "core/serial.hpp"
#include "core/verlet.hpp"

namespace sinterdem {
namespace {

// Copies the strided per-particle blocks of `a` into the new particle order.
template <class T>
void permute_blocks(std::vector<T>& a, std::size_t stride,
                    const std::vector<std::uint32_t>& order) {
    if (stride == 0) return;
    std::vector<T> out(a.size());
    for (std::size_t k = 0; k < order.size(); ++k)
        std::copy_n(a.begin() + static_cast<std::ptrdiff_t>(order[k] * stride), stride,
                    out.begin() + static_cast<std::ptrdiff_t>(k * stride));
    a.swap(out);
}

// Copies block `from` of `a` (stride elements) to block `to` of `b`.
template <class T>
void copy_block(const std::vector<T>& a, std::size_t from, std::vector<T>& b, std::size_t to,
                std::size_t stride) {
    std::copy_n(a.begin() + static_cast<std::ptrdiff_t>(from * stride), stride,
                b.begin() + static_cast<std::ptrdiff_t>(to * stride));
}

template <class T>
void remove_blocks(std::vector<T>& a, std::size_t stride, const std::vector<char>& flag) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < flag.size(); ++i) {
        if (flag[i]) continue;
        if (n != i)
            std::copy_n(a.begin() + static_cast<std::ptrdiff_t>(i * stride), stride,
                        a.begin() + static_cast<std::ptrdiff_t>(n * stride));
        ++n;
    }
    a.resize(n * stride);
}

// Calls fn(Range{bounds[t], bounds[t + 1]}, t) for every range t, one per
// thread of a team. An exception on any thread is rethrown after the team has
// finished (an exception may not leave an OpenMP region). Should the team be
// smaller than asked for, a thread takes several ranges, the later first: a
// range may wait on a later one (the contact stage's crossing pairs), never
// on an earlier one.
template <class Fn>
void guarded_ranges_of(const std::vector<std::size_t>& bounds, Fn&& fn) {
    const int ranges = static_cast<int>(bounds.size()) - 1;
    std::vector<std::exception_ptr> errors(static_cast<std::size_t>(ranges));
    auto run = [&](int t) {
        try {
            fn(Range{bounds[static_cast<std::size_t>(t)], bounds[static_cast<std::size_t>(t) + 1]},
               t);
        } catch (...) {
            errors[static_cast<std::size_t>(t)] = std::current_exception();
        }
    };
    if (ranges <= 1) {  // no team: an OpenMP region costs microseconds
        if (ranges == 1) run(0);
    } else {
#pragma omp parallel num_threads(ranges)
        {
            const int k = omp_get_thread_num(), m = omp_get_num_threads();
            for (int t = k + (ranges - 1 - k) / m * m; t >= 0; t -= m) run(t);
        }
    }
    for (auto& e : errors)
        if (e) std::rethrow_exception(e);
}

// The bounds of the threads' ranges of [0, n) (see thread_range): thread t's
// is [bounds[t], bounds[t + 1]).
std::vector<std::size_t> thread_bounds(std::size_t n, int threads) {
    const int nt = std::max(threads, 1);
    std::vector<std::size_t> bounds(static_cast<std::size_t>(nt) + 1, n);
    for (int t = 0; t < nt; ++t) bounds[static_cast<std::size_t>(t)] = thread_range(n, t, nt).begin;
    return bounds;
}

// Runs fn on every thread's range of [0, n).
template <class Fn>
void guarded_ranges(std::size_t n, int threads, Fn&& fn) {
    guarded_ranges_of(thread_bounds(n, threads), std::forward<Fn>(fn));
}

// force += (gravity / (1/m) + wall force) for the particles [b0, b1), in a loop
// of its own on the raw arrays, so that it vectorises: inside the loop over the
// wall results, which does not, the three divisions per particle ran one at a
// time (perf annotate showed the loop's stores waiting on them). Each component
// is computed as before, so the bits are the same.
void add_weight_and_walls(Particles& p, const std::vector<Vec3>& wall_force, const Vec3& gravity,
                          std::size_t b0, std::size_t b1) {
    double* __restrict f = p.force.data()->data();
    const double* __restrict w = wall_force.data()->data();
    const double* __restrict inv_mass = p.inv_mass.data();
    const double gx = gravity.x(), gy = gravity.y(), gz = gravity.z();
    for (std::size_t a = b0; a < b1; ++a) {
        const std::size_t k = 3 * a;
        f[k] = gx / inv_mass[a] + w[k] + f[k];
        f[k + 1] = gy / inv_mass[a] + w[k + 1] + f[k + 1];
        f[k + 2] = gz / inv_mass[a] + w[k + 2] + f[k + 2];
    }
}

}  // namespace

void World::too_many_touches(std::size_t a, std::size_t n) const {
    std::ostringstream msg;
    msg << "step " << steps << ": particle id " << particles.cold.id[a] << " touches " << n
        << " wall features at once (at most " << wall_slots
        << "); is a mesh folded onto itself near " << particles.x[a].transpose() << "?";
    throw SimulationError(msg.str());
}

const char* stage_name(Stage s) {
    static const char* names[] = {"insert_delete", "move_walls", "kick_drift",
                                  "neighbours",    "contacts",   "observe"};
    return names[static_cast<int>(s)];
}

void World::set_particle_model(std::shared_ptr<const ContactModel> model) {
    require(model != nullptr, "the particles need a contact law");
    if (models_.empty())
        models_.push_back(std::move(model));
    else
        models_[0] = std::move(model);
    for (auto& w : walls_)
        if (w.model_index == 0) w.model = models_[0];
    forces_valid_ = false;
}

int World::add_wall(std::unique_ptr<Wall> wall, std::shared_ptr<const ContactModel> model) {
    require(wall != nullptr, "add_wall: no wall");
    require(!models_.empty(), "set the particles' contact law before adding walls");
    int index = 0;
    if (model) {
        auto it = std::find(models_.begin(), models_.end(), model);
        index = static_cast<int>(it - models_.begin());
        if (it == models_.end()) models_.push_back(model);
    }
    walls_.push_back({std::move(wall), models_[static_cast<std::size_t>(index)], index});
    forces_valid_ = false;
    return static_cast<int>(walls_.size()) - 1;
}

ContactTime World::contact_time(double min_mass) const {
    require(!models_.empty(), "no contact law");
    ContactTime best = models_[0]->contact_time(0.5 * min_mass);  // two equal particles
    for (const auto& w : walls_) {
        ContactTime t = w.model->contact_time(min_mass);  // a wall is infinitely heavy
        if (t.seconds < best.seconds) best = t;
    }
    return best;
}

void World::check_time_step(double min_mass) const {
    require(std::isfinite(dt) && dt > 0, "run.dt must be positive, got " + std::to_string(dt));
    const ContactTime t = contact_time(min_mass);
    if (dt * min_steps_per_contact > t.seconds) {
        std::ostringstream msg;
        msg << "run.dt = " << dt << " s is too large: the shortest contact lasts " << t.seconds
            << " s (set by " << t.cause << "); use run.dt <= " << t.seconds / min_steps_per_contact
            << " s, or run.dt = \"auto\" (" << t.seconds / auto_steps_per_contact << " s)";
        throw InputError(msg.str());
    }
}

int World::history_stride() const {
    int h = 0;
    for (const auto& w : walls_) h = std::max(h, w.model->history_size());
    return h;
}

void World::resize_per_particle() {
    const std::size_t n = particles.size();
    wall_entry_.resize(n, no_wall_entry);
    wall_force_.resize(n, Vec3::Zero());
}

void World::timed(Stage s, void (World::*stage)()) {
    // Every timing_every-th step is timed and counts for that many: reading the
    // clock twice per stage and step costs more than a small case's step. A
    // rebuild times itself (it may fall on any step), so it is left out here.
    if (steps % timing_every != 0) {
        (this->*stage)();
        return;
    }
    const double rebuilt_before = rebuild_seconds_;
    const auto t0 = std::chrono::steady_clock::now();
    (this->*stage)();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    stage_seconds_[static_cast<int>(s)] +=
        timing_every * (seconds - (rebuild_seconds_ - rebuilt_before));
}

void World::step() {
    require(!models_.empty(), "no contact law: call set_particle_model first");
    const std::size_t before = particles.size();
    const bool running = forces_valid_;
    timed(Stage::insert_delete, &World::insert_delete);
    bool fresh = !forces_valid_ || particles.size() != before;
    if (decomposition) fresh = decomposition->any(fresh);  // the rebuild is collective
    if (fresh) {
        // New particles need the forces at the current positions before the
        // first kick. The others keep theirs, from the last step's evaluation
        // at these same positions: a particle's path does not depend on
        // insertions and removals elsewhere.
        resize_per_particle();
        timed(Stage::neighbours, &World::neighbours);
        if (running) {
            kept_force_ = particles.force;
            kept_torque_ = particles.torque;
        }
        timed(Stage::contacts, &World::contacts);
        if (running)
            for (std::size_t a = 0; a < particles.size(); ++a)
                if (particles.cold.id[a] < forces_known_below_) {
                    particles.force[a] = kept_force_[a];
                    particles.torque[a] = kept_torque_[a];
                }
    }
    timed(Stage::move_walls, &World::move_walls);
    timed(Stage::kick_drift, &World::kick_drift);
    timed(Stage::neighbours, &World::neighbours);
    timed(Stage::contacts, &World::contacts_and_kick);
    time += dt;
    ++steps;
    // The deepest wall contact is known from the contact stage; the pair scan
    // and the speeds cost a pass over the lists, so they run every health_every steps.
    if (deepest_wall_.fraction > max_overlap ||
        (health_every > 0 && steps % static_cast<std::uint64_t>(health_every) == 0))
        check_health();
    timed(Stage::observe, &World::observe);
}

namespace {
std::string point_text(const Vec3& x) {
    std::ostringstream out;
    out.precision(4);
    out << "(" << x.x() << ", " << x.y() << ", " << x.z() << ") m";
    return out.str();
}
}  // namespace

void World::check_health() const {
    const auto& p = particles;
    const auto& id = p.cold.id;
    double worst = 0;
    std::size_t worst_pair = 0;
    // Every listed pair: one apart has no overlap, and the flags of the
    // crossing pairs are elsewhere while they are listed.
    for (std::size_t q = 0; q < nbr_.pairs(); ++q) {
        const std::uint32_t a = nbr_.i[q], b = nbr_.j[q];
        const double overlap = p.radius[a] + p.radius[b] - (p.x[a] - p.x[b]).norm();
        const double fraction = overlap / std::min(p.radius[a], p.radius[b]);
        if (fraction > worst) {
            worst = fraction;
            worst_pair = q;
        }
    }
    std::ostringstream msg;
    msg.precision(4);
    if (worst > max_overlap) {
        const std::uint32_t a = nbr_.i[worst_pair], b = nbr_.j[worst_pair];
        const Vec3 n = (p.x[a] - p.x[b]).normalized();
        msg << "step " << steps << ", t = " << time << " s: particles id " << id[a] << " and id "
            << id[b] << " overlap by " << 100 * worst << "% of the smaller radius (limit "
            << 100 * max_overlap << "%, run.max_overlap) at " << point_text(p.x[a])
            << ", closing at " << -(p.v[a] - p.v[b]).dot(n)
            << " m/s: the contact is too soft for the load or the impact, or dt too large";
        throw SimulationError(msg.str());
    }
    if (deepest_wall_.fraction > max_overlap) {
        const std::size_t a = deepest_wall_.particle;
        msg << "step " << steps << ", t = " << time << " s: particle id " << id[a]
            << " overlaps wall "
            << walls_[static_cast<std::size_t>(deepest_wall_.wall)].wall->name() << " by "
            << 100 * deepest_wall_.fraction << "% of its radius (limit " << 100 * max_overlap
            << "%, run.max_overlap) at " << point_text(p.x[a])
            << ": the contact is too soft for the load or the impact, or dt too large";
        throw SimulationError(msg.str());
    }
    for (std::size_t i = 0; i < p.size(); ++i)
        if (p.v[i].squaredNorm() > max_speed * max_speed) {
            msg << "step " << steps << ", t = " << time << " s: particle id " << id[i]
                << " moves at " << p.v[i].norm() << " m/s (limit " << max_speed
                << " m/s, run.max_speed) at " << point_text(p.x[i]) << ", with a force of "
                << p.force[i].norm() << " N";
            throw SimulationError(msg.str());
        }
}

void World::insert_delete() {
    for (auto& hook : insert_delete_stage) hook(*this);
}

void World::move_walls() {
    for (auto& w : walls_) w.wall->advance(time + dt, dt);
}

void World::observe() {
    for (auto& hook : observe_stage) hook(*this);
}

void World::kick_drift() {
    auto& p = particles;
    const double h = 0.5 * dt;
    const std::size_t n = owned_end();  // ghosts move with their owners' updates
    const int nt = team(n);
    // The drift since the last rebuild is measured in the same pass (the
    // neighbours stage needs its largest), not in a pass of its own.
    const bool known = x_at_rebuild_.size() >= n;
    drift_of_.assign(static_cast<std::size_t>(std::max(nt, 1)), 0.0);
    speed_of_.assign(drift_of_.size(), HUGE_VAL);
    const std::vector<Vec3>* reference = known ? &x_at_rebuild_ : nullptr;
    // Each thread takes the range it had in the contact stage, whose forces and
    // velocities it wrote last (in its cache, not the other core's).
    guarded_ranges_of(particle_bounds(n), [&](Range r, int t) {
        half_kick(p, r.begin, r.end, h);
        drift_of_[static_cast<std::size_t>(t)] =
            drift(p, r.begin, r.end, dt, reference,
                  known && !inv_margin2_.empty() ? inv_margin2_.data() : nullptr,
                  pruned_list_ ? &speed_of_[static_cast<std::size_t>(t)] : nullptr);
    });
    const double scale = inv_margin2_.empty() ? 1.0 : 0.5 * skin;
    max_drift_ = scale * std::sqrt(*std::max_element(drift_of_.begin(), drift_of_.end()));
    // No particle moved farther since the prune than the steps' largest moves added up.
    prune_drift_ += scale * dt * std::sqrt(*std::max_element(speed_of_.begin(), speed_of_.end()));
}

std::vector<std::size_t> World::particle_bounds(std::size_t n) const {
    const int nt = team(n);
    std::vector<std::size_t> bounds = thread_bounds(n, nt);
    if (nt > 1 && split_.size() == bounds.size() && split_.back() == particles.size())
        for (std::size_t t = 0; t + 1 < bounds.size(); ++t) bounds[t] = std::min(n, split_[t]);
    return bounds;
}

void World::for_each_particle_range(const std::function<void(Range, int)>& fn) const {
    guarded_ranges_of(particle_bounds(particles.size()), fn);
}

void World::throw_if_blown_up() const {
    const auto& p = particles;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (!p.x[i].allFinite() || !p.v[i].allFinite()) {
            std::ostringstream msg;
            msg << "step " << steps << ", t = " << time << " s: particle id " << p.cold.id[i]
                << " has a position or velocity that is not a finite number (the run blew "
                   "up; try a smaller run.dt)";
            throw SimulationError(msg.str());
        }
}

void World::neighbours() {
    const std::size_t n = particles.size();
    const bool append = can_append();
    bool need = !forces_valid_ || (n != n_at_rebuild_ && !append);
    if (!need) {
        double wall_moved = 0;
        for (const auto& w : walls_)
            wall_moved = std::max(wall_moved, w.wall->moved_since_rebuild());
        // Each rank checks its own particles; the decision is then taken by all.
        if (std::isinf(max_drift_)) throw_if_blown_up();
        need = max_drift_ + wall_moved > 0.5 * skin;
    }
    // The pruned list is redone when a particle has moved prune_fraction of its
    // margin since the last prune (with ranks, any particle: a ghost moves
    // with its owner). One reduction for both decisions: 2 rebuild, 1 prune.
    bool prune = pruned_list_ && !(prune_drift_ <= prune_fraction * 0.5 * skin);
    if (decomposition) {
        const double due = decomposition->max(need ? 2.0 : prune ? 1.0 : 0.0);
        need = due == 2.0;
        prune = due == 1.0;
    }
    if (need)
        rebuild();
    else if (append)
        append_to_lists();
    else if (decomposition)
        decomposition->update_ghosts(*this);
    if (prune && !need && !append) {
        // A pruned list that lasted only a few steps costs more than it saves
        // (a pass over the full list per prune): the rest of this rebuild's
        // interval checks the full list.
        if (steps - step_at_prune_ < min_steps_per_prune) pruned_list_ = false;
        prunes_ += pruned_list_;
        prune_pairs();
    }
}

void World::prune_after_rebuild() {
    // Pruned if the last interval between rebuilds would have let a pruned
    // list last min_steps_per_prune steps (drift grows about linearly with
    // the steps); the first interval is tried.
    const std::uint64_t interval = steps - step_at_rebuild_;
    pruned_list_ = pruning() && (rebuilds_ == 0 || static_cast<double>(interval) * prune_fraction >=
                                                       min_steps_per_prune);
    step_at_rebuild_ = steps;
    prune_pairs();
}

void World::prune_pairs() {
    return_crossing_history();
    const auto& p = particles;
    const std::size_t n = p.size();
    const std::size_t h = static_cast<std::size_t>(models_[0]->history_size());
    step_at_prune_ = steps;
    ++prune_count_;
    if (!pruned_list_) {  // every listed pair
        active_.resize(nbr_.pairs());
        std::iota(active_.begin(), active_.end(), 0u);
        active_row_.assign(nbr_.row.begin(), nbr_.row.end());
        active_row_.resize(n + 1, nbr_.row.empty() ? 0u : nbr_.row.back());
        return;
    }
    active_.clear();
    active_row_.assign(n + 1, 0);
    const double f = prune_fraction;
    for (std::size_t a = 0; a < n; ++a) {
        active_row_[a] = static_cast<std::uint32_t>(active_.size());
        const double ma = margin_of(a);
        for (std::uint32_t q = nbr_.row[a]; q < nbr_.row[a + 1]; ++q) {
            const std::uint32_t b = nbr_.j[q];
            const double mb = margin_of(b);
            // While each particle stays within f of its margin, this pair's
            // surfaces close by less than f (ma + mb).
            const double reach = p.radius[a] + p.radius[b] + f * (ma + mb);
            if ((p.x[a] - p.x[b]).squaredNorm() < reach * reach) {
                active_.push_back(q);
            } else if (pair_touching_[q]) {
                // It ended since the last step: cleared as the contact stage
                // would at its next look.
                std::fill_n(pair_history_.begin() + static_cast<std::ptrdiff_t>(q * h), h, 0.0);
                pair_touching_[q] = 0;
            }
        }
    }
    active_row_[n] = static_cast<std::uint32_t>(active_.size());
    prune_drift_ = 0;
}

std::uint32_t World::first_active(std::size_t a, std::uint32_t q) const {
    return static_cast<std::uint32_t>(std::lower_bound(active_.begin() + active_row_[a],
                                                       active_.begin() + active_row_[a + 1], q) -
                                      active_.begin());
}

void World::save_pair_history() {
    return_crossing_history();
    if (history_saved_) return;
    saved_.clear();
    saved_values_.clear();
    const std::size_t h =
        models_.empty() ? 0 : static_cast<std::size_t>(models_[0]->history_size());
    const auto& id = particles.cold.id;
    for (std::size_t q = 0; q < nbr_.pairs() && h > 0; ++q) {
        const double* v = &pair_history_[q * h];
        if (std::all_of(v, v + h, [](double e) { return e == 0.0; })) continue;
        const std::uint32_t a = id[nbr_.i[q]], b = id[nbr_.j[q]];
        saved_.push_back({SavedHistory::key_of(a, b),
                          a < b,
                          {},
                          static_cast<std::uint32_t>(saved_values_.size())});
        saved_values_.insert(saved_values_.end(), v, v + h);
    }
    history_saved_ = true;
}

void World::restore_pair_history() {
    const std::size_t h = static_cast<std::size_t>(models_[0]->history_size());
    pair_history_.assign(nbr_.pairs() * h, 0.0);
    // Pairs with history may be touching; the others start apart with zero history.
    pair_touching_.assign(nbr_.pairs(), 0);
    const auto& id = particles.cold.id;
    // Saved history e goes to listed pair q (a key saved twice: the first counts).
    auto restore = [&](std::size_t q, const SavedHistory& e) {
        if (pair_touching_[q]) return;
        const std::uint32_t a = id[nbr_.i[q]], b = id[nbr_.j[q]];
        const double sign = (e.low_is_i == (a < b)) ? 1.0 : -1.0;
        for (std::size_t k = 0; k < h; ++k)
            pair_history_[q * h + k] = sign * saved_values_[e.offset + k];
        pair_touching_[q] = 1;
    };
    std::uint32_t max_id = 0;
    for (const std::uint32_t v : id) max_id = std::max(max_id, v);
    const bool any = h > 0 && !saved_.empty();
    if (any && max_id <= 8 * id.size() + 1024) {
        // Each saved history finds its pair: the particles' places by id, then
        // the partner in the row of the lower place (a row is sorted by
        // partner). One lookup per saved history, a touching pair, instead of
        // a hash lookup per listed pair, most of which find nothing.
        constexpr std::uint32_t absent = 0xffffffffu;
        std::vector<std::uint32_t> place(std::size_t{max_id} + 1, absent);
        for (std::size_t a = 0; a < id.size(); ++a) place[id[a]] = static_cast<std::uint32_t>(a);
        for (const SavedHistory& e : saved_) {
            const std::uint32_t low = e.low_id(), high = e.high_id();
            if (low > max_id || high > max_id) continue;
            const std::uint32_t p = place[low], r = place[high];
            if (p == absent || r == absent) continue;
            const std::uint32_t i = std::min(p, r), j = std::max(p, r);
            const auto row_begin = nbr_.j.begin() + nbr_.row[i],
                       row_end = nbr_.j.begin() + nbr_.row[i + 1];
            const auto at = std::lower_bound(row_begin, row_end, j);
            if (at != row_end && *at == j)
                restore(static_cast<std::size_t>(at - nbr_.j.begin()), e);
        }
    } else if (any) {
        // Ids far beyond the particles' count (many removed): by key.
        KeyIndex by_key(saved_.size());
        for (std::size_t k = 0; k < saved_.size(); ++k)
            by_key.insert(saved_[k].key, static_cast<std::uint32_t>(k));
        for (std::size_t q = 0; q < nbr_.pairs(); ++q) {
            const std::uint32_t a = id[nbr_.i[q]], b = id[nbr_.j[q]];
            const std::uint32_t k = by_key.find(SavedHistory::key_of(a, b));
            if (k != KeyIndex::not_found) restore(q, saved_[k]);
        }
    }
    saved_.clear();
    saved_values_.clear();
    history_saved_ = false;
}

void World::remove_particles(const std::vector<char>& flag) {
    require(flag.size() == particles.size(), "remove_particles: one flag per particle");
    save_pair_history();
    resize_per_particle();
    std::size_t before_ghosts = 0, ghosts_removed = 0;
    for (std::size_t i = 0; i < flag.size(); ++i) {
        if (!flag[i]) continue;
        before_ghosts += i < ghost_begin_;
        ghosts_removed += is_ghost(i);
    }
    ghost_begin_ -= before_ghosts;
    ghosts_ -= ghosts_removed;
    particles.remove(flag);
    remove_blocks(wall_entry_, 1, flag);  // the pool is compacted at the next rebuild
    remove_blocks(wall_force_, 1, flag);
    forces_valid_ = false;
}

void World::rebuild() {
    const auto t0 = std::chrono::steady_clock::now();
    save_pair_history();
    // The list's history now lives in saved_ until restore_pair_history() fills
    // the new list's: freeing it here lowers the peak memory of a rebuild.
    std::vector<double>().swap(pair_history_);
    resize_per_particle();
    if (decomposition) {
        // Now owned particles, then ghosts. The owned ones carry their forces,
        // so the forces stay valid (removing and appending would say otherwise).
        const bool valid = forces_valid_;
        decomposition->exchange(*this);
        forces_valid_ = valid;
    }
    auto& p = particles;
    double r_max = 0;
    for (double r : p.radius) r_max = std::max(r_max, r);
    const CellGrid grid = make_grid(p.x, 2 * r_max + skin);
    auto order = cell_order(p.x, grid);
    if (ghosts_ > 0) {
        // Owned particles first and ghosts last, each in cell order.
        const std::size_t owned = ghost_begin_;
        std::stable_partition(order.begin(), order.end(),
                              [owned](std::uint32_t k) { return k < owned; });
    }
    p.permute(order);
    permute_blocks(wall_entry_, 1, order);
    if (decomposition) decomposition->permuted(order);
    set_margins(0);
    nbr_.build(p, grid, skin, threads, owned_end(), margin_);
    restore_pair_history();
    build_wall_candidates();
    x_at_rebuild_ = p.x;
    n_at_rebuild_ = p.size();
    prune_after_rebuild();
    for (auto& w : walls_) w.wall->mark_rebuilt();
    ++rebuilds_;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rebuild_seconds_ += seconds;
    stage_seconds_[static_cast<int>(Stage::neighbours)] += seconds;
}

void World::set_margins(std::size_t from) {
    if (!(skin_lookahead > 0) || !(skin > 0) || decomposition) {
        margin_.clear();
        inv_margin2_.clear();
        return;
    }
    const auto& p = particles;
    const double base = 0.5 * skin, cap = 0.5 * largest_skin();
    margin_.resize(p.size());
    inv_margin2_.resize(p.size());
    for (std::size_t a = from; a < p.size(); ++a) {
        const double m = std::clamp(p.v[a].norm() * skin_lookahead, base, cap);
        margin_[a] = m;
        // The drift is measured against skin / 2 (see max_drift_): a margin of
        // skin / 2 gives the same test as without margins.
        inv_margin2_[a] = 1 / (m * m);
    }
}

bool World::can_append() const {
    // A rebuild is due anyway if the new particles are many (the list build
    // is then cheaper than the pass below per new particle).
    const std::size_t n = particles.size(), n0 = n_at_rebuild_;
    return forces_valid_ && !decomposition && ghosts_ == 0 && n > n0 &&
           x_at_rebuild_.size() == n0 && wall_row_.size() == n0 + 1 && (n - n0) * 16 <= n0;
}

// The new particles [n0, n) keep their places: they are listed against every
// particle at its place at the last rebuild (x_at_rebuild_), with the same
// rule as a rebuild, so the lists stay valid until the drift test asks for the
// next one. Their pairs with old particles come at the ends of the old rows
// (a new index is larger than any listed one); the old pairs keep their history.
void World::append_to_lists() {
    const auto t0 = std::chrono::steady_clock::now();
    return_crossing_history();
    auto& p = particles;
    const std::size_t n0 = n_at_rebuild_, n = p.size();
    set_margins(n0);
    x_at_rebuild_.insert(x_at_rebuild_.end(), p.x.begin() + static_cast<std::ptrdiff_t>(n0),
                         p.x.end());
    const double base = 0.5 * skin;
    // Only old particles in the new ones' box, widened by the largest reach, can pair with them.
    double r_max = 0, m_max = base, r_new = 0, m_new = base;
    Vec3 lo = x_at_rebuild_[n0], hi = lo;
    for (std::size_t a = 0; a < n; ++a) {
        r_max = std::max(r_max, p.radius[a]);
        m_max = std::max(m_max, margin_of(a));
        if (a < n0) continue;
        r_new = std::max(r_new, p.radius[a]);
        m_new = std::max(m_new, margin_of(a));
        lo = lo.cwiseMin(x_at_rebuild_[a]);
        hi = hi.cwiseMax(x_at_rebuild_[a]);
    }
    const Vec3 widen = Vec3::Constant(r_max + r_new + m_max + m_new);
    lo -= widen;
    hi += widen;
    std::vector<NeighbourList::Pair> added;
    for (std::size_t b = 0; b < n; ++b) {
        const Vec3& xb = x_at_rebuild_[b];
        if ((xb.array() < lo.array()).any() || (xb.array() > hi.array()).any()) continue;
        for (std::size_t k = std::max(n0, b + 1); k < n; ++k) {
            const double reach = p.radius[b] + p.radius[k] + margin_of(b) + margin_of(k);
            if ((xb - x_at_rebuild_[k]).squaredNorm() < reach * reach)
                added.push_back({static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(k)});
        }
    }
    std::vector<std::uint32_t> old_of;
    nbr_.add_pairs(std::move(added), n, old_of);
    const std::size_t h = static_cast<std::size_t>(models_[0]->history_size());
    std::vector<double> history(old_of.size() * h, 0.0);
    std::vector<std::uint8_t> touching(old_of.size(), 0);
    for (std::size_t q = 0; q < old_of.size(); ++q) {
        if (old_of[q] == NeighbourList::new_pair) continue;
        std::copy_n(pair_history_.begin() + static_cast<std::ptrdiff_t>(old_of[q] * h), h,
                    history.begin() + static_cast<std::ptrdiff_t>(q * h));
        touching[q] = pair_touching_[old_of[q]];
    }
    pair_history_.swap(history);
    pair_touching_.swap(touching);
    // The new particles' wall candidates, and a pool entry for each that has some.
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    for (std::size_t a = n0; a < n; ++a) {
        const std::size_t before = wall_cand_feature_.size();
        wall_candidates_of(a, wall_cand_feature_, wall_cand_wall_);
        const auto count = static_cast<std::uint32_t>(wall_cand_feature_.size() - before);
        wall_row_.push_back(wall_row_.back() + count);
        if (count == 0) continue;
        wall_entry_[a] = static_cast<std::uint32_t>(wall_key_.size() / wall_slots);
        wall_key_.resize(wall_key_.size() + wall_slots, empty_slot);
        wall_normal_.resize(wall_normal_.size() + wall_slots, Vec3::Zero());
        wall_history_.resize(wall_history_.size() + wall_slots * hw, 0.0);
    }
    n_at_rebuild_ = n;
    prune_pairs();
    split_stale_ = true;
    ++appends_;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    rebuild_seconds_ += seconds;
    stage_seconds_[static_cast<int>(Stage::neighbours)] += seconds;
}

void World::wall_candidates_of(std::size_t a, std::vector<std::uint32_t>& feature,
                               std::vector<std::uint32_t>& wall) const {
    // A ghost's wall contacts are its owner's to compute.
    if (is_ghost(a)) return;
    const double own_skin = 2 * margin_of(a);
    for (std::size_t w = 0; w < walls_.size(); ++w) {
        walls_[w].wall->candidates(particles.x[a], particles.radius[a], own_skin, feature);
        wall.resize(feature.size(), static_cast<std::uint32_t>(w));
    }
}

void World::build_wall_candidates() {
    const std::size_t n = particles.size();
    const int nt = team(n);
    std::vector<std::vector<std::uint32_t>> part_wall(static_cast<std::size_t>(nt)),
        part_feature(static_cast<std::size_t>(nt));
    std::vector<std::uint32_t> count(n, 0);
    guarded_ranges(n, nt, [&](Range r, int t) {
        auto& ow = part_wall[static_cast<std::size_t>(t)];
        auto& of = part_feature[static_cast<std::size_t>(t)];
        for (std::size_t a = r.begin; a < r.end; ++a) {
            const std::size_t before = of.size();
            wall_candidates_of(a, of, ow);
            count[a] = static_cast<std::uint32_t>(of.size() - before);
        }
    });
    wall_row_.assign(n + 1, 0);
    for (std::size_t a = 0; a < n; ++a) wall_row_[a + 1] = wall_row_[a] + count[a];
    compact_wall_slots(count);
    wall_cand_wall_.clear();
    wall_cand_feature_.clear();
    for (int t = 0; t < nt; ++t) {
        const auto& ow = part_wall[static_cast<std::size_t>(t)];
        const auto& of = part_feature[static_cast<std::size_t>(t)];
        wall_cand_wall_.insert(wall_cand_wall_.end(), ow.begin(), ow.end());
        wall_cand_feature_.insert(wall_cand_feature_.end(), of.begin(), of.end());
    }
}

void World::compact_wall_slots(const std::vector<std::uint32_t>& candidates) {
    // Only a particle with wall candidates keeps wall slots (a particle far from
    // every wall has no wall history); the others' entries are dropped, so the
    // pool holds a few particles of a bed, not all of them.
    const std::size_t n = particles.size(), hw = static_cast<std::size_t>(history_stride());
    std::size_t kept = 0;
    for (std::size_t a = 0; a < n; ++a) kept += candidates[a] > 0;
    std::vector<std::uint64_t> key(kept * wall_slots, empty_slot);
    std::vector<Vec3> normal(kept * wall_slots, Vec3::Zero());
    std::vector<double> history(kept * wall_slots * hw, 0.0);
    std::uint32_t next = 0;
    for (std::size_t a = 0; a < n; ++a) {
        const std::uint32_t old = wall_entry_[a];
        if (candidates[a] == 0) {
            wall_entry_[a] = no_wall_entry;
            continue;
        }
        if (old != no_wall_entry) {
            copy_block(wall_key_, old, key, next, wall_slots);
            copy_block(wall_normal_, old, normal, next, wall_slots);
            copy_block(wall_history_, old, history, next, wall_slots * hw);
        }
        wall_entry_[a] = next++;
    }
    wall_key_.swap(key);
    wall_normal_.swap(normal);
    wall_history_.swap(history);
}

// Matches particle a's touches with its wall history slots: the same feature
// keeps its slot; a new feature of the same wall whose normal is close to a lost
// one takes over its history (a sphere rolling from one triangle to the next
// keeps its tangential spring); the rest start at zero in an empty slot. Slots
// no touch kept are emptied. Every slot used takes its touch's normal.
void World::match_wall_slots(std::size_t a, const std::vector<WallTouch>& touches,
                             const std::vector<int>& touch_wall, std::size_t hw,
                             std::array<int, max_touches>& slot_of) {
    const std::size_t entry = wall_entry_[a];  // set at the rebuild: a has candidates
    std::uint64_t* keys = &wall_key_[entry * wall_slots];
    Vec3* slot_normal = &wall_normal_[entry * wall_slots];
    double* hist = wall_history_.data() + entry * wall_slots * hw;
    std::array<bool, wall_slots> used{};
    if (touches.size() > slot_of.size()) too_many_touches(a, touches.size());
    auto key_of = [&](std::size_t k) {
        return std::uint64_t(touch_wall[k]) << 32 | touches[k].feature;
    };
    for (std::size_t k = 0; k < touches.size(); ++k) {
        slot_of[k] = -1;
        for (int s = 0; s < wall_slots; ++s)
            if (keys[s] == key_of(k) && !used[static_cast<std::size_t>(s)]) {
                slot_of[k] = s;
                used[static_cast<std::size_t>(s)] = true;
                break;
            }
    }
    for (std::size_t k = 0; k < touches.size(); ++k) {
        if (slot_of[k] >= 0) continue;
        for (int s = 0; s < wall_slots; ++s)
            if (!used[static_cast<std::size_t>(s)] && keys[s] != empty_slot &&
                (keys[s] >> 32) == static_cast<std::uint64_t>(touch_wall[k]) &&
                slot_normal[s].dot(touches[k].normal) > history_transfer_cos) {
                slot_of[k] = s;
                used[static_cast<std::size_t>(s)] = true;
                keys[s] = key_of(k);
                break;
            }
    }
    for (int s = 0; s < wall_slots; ++s)
        if (!used[static_cast<std::size_t>(s)] && keys[s] != empty_slot) {
            keys[s] = empty_slot;
            std::fill(hist + s * hw, hist + (s + 1) * hw, 0.0);
        }
    for (std::size_t k = 0; k < touches.size(); ++k) {
        if (slot_of[k] < 0) {
            int s = 0;
            while (s < wall_slots && keys[s] != empty_slot) ++s;
            if (s == wall_slots) too_many_touches(a, touches.size());
            keys[s] = key_of(k);
            slot_of[k] = s;
        }
        slot_normal[slot_of[k]] = touches[k].normal;
    }
}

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
    const std::size_t hp = static_cast<std::size_t>(models_[0]->history_size());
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
    // Past about 100k particles their state no longer fits in the cache: the
    // pair check also prefetches the partner's radius, masses and sums, and each
    // thread's range is done in blocks of 2048 particles (see below). In the
    // bench's bed of 1.1M spheres each was 10 to 20% faster; in its 17k bed,
    // 2 to 3% slower, so a small case keeps one block and a loop without them.
    const bool far = n > 100000;
    const std::size_t particles_per_block = far ? 2048 : n;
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

        // Runs batch k's law and adds its terms. Pair batch 0 with `crossing`
        // holds crossing pairs: their terms on j are added, those on i kept for
        // the thread of i.
        auto flush = [&](std::size_t k, bool crossing = false) {
            ContactBatch& b = batches[k];
            if (b.size == 0) return;
            if (k == 0) complete_pair_kinematics(b);
            b.load_history();
            b.clear_results();
            models_[k == 0 ? 0 : k - 1]->apply(b, ctx);
            if (advance_history) b.store_history();
            if (k == 0 && !crossing) {
                // Add each pair's force to both particles now, in pair order.
                for (int c = 0; c < b.size; ++c) {
                    const std::uint32_t q = b.slot[static_cast<std::size_t>(c)];
                    const std::uint32_t i = nbr_.i[q], j = nbr_.j[q];
                    const Vec3 f = b.force.at(c);
                    p.force[i] += f;
                    p.torque[i] += b.torque_i.at(c);
                    p.force[j] -= f;
                    p.torque[j] += b.torque_j.at(c);
                }
            } else if (k == 0) {
                // The slot is the pair's place in crossing_pairs_.
                for (int c = 0; c < b.size; ++c) {
                    const std::uint32_t s = b.slot[static_cast<std::size_t>(c)];
                    const std::uint32_t j = nbr_.j[crossing_pairs_[s]];
                    p.force[j] -= b.force.at(c);
                    p.torque[j] += b.torque_j.at(c);
                    crossing_term_[s] = {b.force.at(c), b.torque_i.at(c)};
                }
            } else {
                for (int c = 0; c < b.size; ++c)
                    wall_results[b.slot[static_cast<std::size_t>(c)]] = {b.force.at(c),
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
        auto detect_pairs = [&](auto far_tag, auto indexed_tag, auto crossing_tag,
                                const std::vector<std::uint32_t>& pairs, std::uint32_t k0,
                                std::uint32_t k1) __attribute__((always_inline)) {
            constexpr bool far_prefetch = decltype(far_tag)::value;
            // An unpruned list is every listed pair in order: q = k, without the
            // index's loads (3 to 4% of the bed's time).
            constexpr bool indexed = decltype(indexed_tag)::value;
            // The crossing pairs of this thread's j (indexed): a touching one's slot
            // is its place k in the list, where its terms and touch go.
            constexpr bool crossing = decltype(crossing_tag)::value;
            // Locals, not references: a store of a byte (the touching flag) may
            // alias anything, so the compiler would otherwise load every captured
            // value and every vector's data pointer again after each one.
            const std::size_t h = hp;
            // The prefetches stay within [k0, k1): past it lie a row's crossing
            // pairs or another thread's, whose lines a prefetch would pull into
            // this core (their partners' places, which the other core writes in
            // its drift, and their histories, with the intent to write).
            const std::size_t prefetch_end = k1 > prefetch_pairs ? k1 - prefetch_pairs : 0;
            constexpr std::uint32_t chunk = 32;
            std::array<std::uint32_t, chunk> touching;
            const std::uint32_t* const checked = pairs.data();
            const std::uint32_t* const owner = nbr_.i.data();
            const std::uint32_t* const partner = nbr_.j.data();
            const Vec3* const x = p.x.data();
            const double* const xyz = x->data();  // x, y, z of one particle after another
            const double* const vel = p.v.data()->data();
            const double* const spin = p.omega.data()->data();
            const double* const radius = p.radius.data();
            const double* const inv_mass = p.inv_mass.data();
            const double* const inv_inertia = p.inv_inertia.data();
            // A crossing pair's history and flag are by place k (see
            // crossing_history_), another pair's by its index q.
            double* const history = crossing ? crossing_history_.data() : pair_history_.data();
            std::uint8_t* const was_touching =
                crossing ? crossing_touch_.data() : pair_touching_.data();
            const Vec3* const force_sum = p.force.data();
            const Vec3* const torque_sum = p.torque.data();
            const SphereArrays arrays{x, p.v.data(), p.omega.data(), radius, inv_mass, inv_inertia};
            const SphereCopy* const copy = crossing_copy_.data();
            const std::uint32_t* const row_of = crossing_row_of_.data();
            for (std::uint32_t from = k0; from < k1; from += chunk) {
                const std::uint32_t to = std::min(k1, from + chunk);
                int n_touching = 0;
                for (std::uint32_t k = from; k < to; ++k) {
                    const std::uint32_t q = indexed ? checked[k] : k;
                    const std::uint32_t a = owner[q], b = partner[q];
                    // A crossing pair's i: its place from the copy.
                    const double* const xa =
                        crossing ? copy[row_of[k]].x.data() : xyz + 3 * std::size_t{a};
                    const double reach = radius[a] + radius[b];
                    const double* const xb = xyz + 3 * std::size_t{b};
                    const double dx = xa[0] - xb[0], dy = xa[1] - xb[1], dz = xa[2] - xb[2];
                    const bool touch = !(dx * dx + dy * dy + dz * dz >= reach * reach);
                    touching[static_cast<std::size_t>(n_touching)] = crossing ? k : q;
                    n_touching += touch;
                    const std::size_t at = crossing ? k : q;  // its history and flag
                    // The history of the pairs ahead: the hardware does not fetch
                    // it in time.
                    if (k < prefetch_end) {
                        const std::size_t q_ahead =
                            indexed ? checked[k + prefetch_pairs] : k + prefetch_pairs;
                        __builtin_prefetch(history + (crossing ? k + prefetch_pairs : q_ahead) * h,
                                           1);
                        // The state of the partner ahead: in a bed of a million spheres
                        // it is often out of cache (a neighbour in the next slice of
                        // cells is a slice's spheres away), and the lanes' stores
                        // waited on its loads.
                        const std::size_t b_ahead = partner[q_ahead];
                        const std::size_t ahead = 3 * b_ahead;
                        __builtin_prefetch(xyz + ahead);
                        __builtin_prefetch(vel + ahead);
                        __builtin_prefetch(spin + ahead);
                        if constexpr (far_prefetch) {
                            __builtin_prefetch(radius + b_ahead);
                            __builtin_prefetch(inv_mass + b_ahead);
                            __builtin_prefetch(inv_inertia + b_ahead);
                        }
                        // A crossing pair's i is the other thread's copy, in the
                        // other core's cache: fetched ahead too.
                        if constexpr (crossing) {
                            const char* const c_ahead =
                                reinterpret_cast<const char*>(copy + row_of[k + prefetch_pairs]);
                            __builtin_prefetch(c_ahead);
                            __builtin_prefetch(c_ahead + sizeof(SphereCopy) - 1);
                            const std::size_t a_ahead = owner[q_ahead];
                            __builtin_prefetch(radius + a_ahead);
                            __builtin_prefetch(inv_mass + a_ahead);
                            __builtin_prefetch(inv_inertia + a_ahead);
                        }
                    }
                    // The contact ended: clear its history once. One branch on both
                    // flags, rarely taken: `was_touching[q] && !touch` branched on the
                    // flag alone, which is one for half the pairs in no order a
                    // predictor learns.
                    const unsigned ended = was_touching[at] & static_cast<unsigned>(!touch);
                    if (ended) std::fill_n(history + at * h, h, 0.0);
                    was_touching[at] = touch;
                }
                for (int m = 0; m < n_touching; ++m) {
                    const std::uint32_t slot = touching[static_cast<std::size_t>(m)];
                    const std::uint32_t q = crossing ? checked[slot] : slot;
                    ContactBatch& bt = batches[0];
                    const int c = bt.add(slot, history + (crossing ? slot : q) * h);
                    if constexpr (crossing)
                        add_pair_state(bt, c, copy[row_of[slot]], arrays, owner[q], partner[q]);
                    else
                        add_pair_state(bt, c, arrays, owner[q], partner[q]);
                    // The partner's sums, which the flush adds to up to a batch
                    // later: a partner beyond the block is often out of cache.
                    if constexpr (far_prefetch) {
                        __builtin_prefetch(force_sum + partner[q], 1);
                        __builtin_prefetch(torque_sum + partner[q], 1);
                    }
                    if (bt.full()) flush(0, crossing);
                }
            }
        };

        // The loop for the case's size, chosen once (a branch in it cost 2%).
        // The pairs [k0, k1) of the pruned list (or of every listed pair).
        auto detect = [&](std::uint32_t k0, std::uint32_t k1) {
            constexpr std::false_type own;
            if (far && pruned_list_)
                detect_pairs(std::true_type{}, std::true_type{}, own, active_, k0, k1);
            else if (far)
                detect_pairs(std::true_type{}, std::false_type{}, own, active_, k0, k1);
            else if (pruned_list_)
                detect_pairs(std::false_type{}, std::true_type{}, own, active_, k0, k1);
            else
                detect_pairs(std::false_type{}, std::false_type{}, own, active_, k0, k1);
        };
        auto detect_crossing = [&](std::uint32_t k0, std::uint32_t k1) {
            constexpr std::true_type yes;
            if (far)
                detect_pairs(yes, yes, yes, crossing_pairs_, k0, k1);
            else
                detect_pairs(std::false_type{}, yes, yes, crossing_pairs_, k0, k1);
        };

        const auto started = std::chrono::steady_clock::now();
        // The first of this range's rows with crossing pairs, an index into crossing_.
        const std::size_t first_row = first_crossing_row(r.begin);
        // Their spheres' state, for the threads of their j (see crossing_copy_).
        copy_crossing_spheres(bounds, t, stage);
        // The pair terms are summed in the particle's force and torque
        // themselves, which sum_forces() then completes (a separate array of
        // pair sums was 48 bytes more per particle to carry through the cache).
        std::fill(p.force.begin() + r.begin, p.force.begin() + r.end, Vec3::Zero());
        std::fill(p.torque.begin() + r.begin, p.torque.begin() + r.end, Vec3::Zero());
        {
            // Published on the way out even if the detection throws, so that no
            // thread waits on this one forever (the error is rethrown after the team).
            struct Publish {
                std::atomic<std::uint64_t>& flag;
                std::uint64_t stage;
                ~Publish() { flag.store(stage, std::memory_order_release); }
            } publish{crossing_done_[static_cast<std::size_t>(t)].stage, stage};
            // The copies of the earlier ranges' spheres that this range's crossing pairs read.
            if (crossing_split_[static_cast<std::size_t>(t)] <
                crossing_split_[static_cast<std::size_t>(t) + 1])
                for (int u = 0; u < t; ++u) copy_crossing_spheres(bounds, u, stage, true);
            detect_crossing(
                static_cast<std::uint32_t>(crossing_split_[static_cast<std::size_t>(t)]),
                static_cast<std::uint32_t>(crossing_split_[static_cast<std::size_t>(t) + 1]));
            flush(0, true);
        }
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
        // The wall contacts of the particles [b0, b1), into their batches; their
        // results are kept in wall_results, one run per particle from wall_first.
        auto wall_contacts = [&](std::size_t b0, std::size_t b1) {
            wall_results.clear();
            wall_first.assign(b1 - b0 + 1, 0);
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
            for (std::size_t a = b0; a < b1; ++a) {
                // The candidates of the particle `wall_ahead` later on its first
                // wall (most have one).
                if (const std::size_t ahead = a + wall_ahead;
                    ahead < b1 && wall_row_[ahead] < wall_row_[ahead + 1]) {
                    const std::uint32_t k = wall_row_[ahead];
                    walls_[wall_cand_wall_[k]].wall->prefetch(group(k, group_end(ahead, k)));
                }
                const Vec3 &xa = p.x[a], &va = p.v[a], &wa = p.omega[a];
                const double ra = p.radius[a];
                // Wall contacts: candidates are grouped by wall. A particle with no
                // candidates has no wall slots in use (cleared at the rebuild).
                if (wall_row_[a] == wall_row_[a + 1]) {
                    wall_first[a - b0] = static_cast<std::uint32_t>(wall_results.size());
                    continue;
                }
                touches.clear();
                touch_wall.clear();
                for (std::uint32_t k = wall_row_[a]; k < wall_row_[a + 1];) {
                    const std::uint32_t w = wall_cand_wall_[k], e = group_end(a, k);
                    walls_[w].wall->touches(xa, ra, group(k, e), touches);
                    touch_wall.resize(touches.size(), static_cast<int>(w));
                    k = e;
                }
                std::array<int, max_touches> slot_of;  // set for every touch
                match_wall_slots(a, touches, touch_wall, hw, slot_of);
                double* hist = wall_history_.data() + std::size_t{wall_entry_[a]} * wall_slots * hw;
                wall_first[a - b0] = static_cast<std::uint32_t>(wall_results.size());
                for (std::size_t k = 0; k < touches.size(); ++k) {
                    const WallTouch& tw = touches[k];
                    const WallEntry& we = walls_[static_cast<std::size_t>(touch_wall[k])];
                    const std::size_t bi = 1 + static_cast<std::size_t>(we.model_index);
                    ContactBatch& bt = batches[bi];
                    const int c = bt.add(static_cast<std::uint32_t>(wall_results.size()),
                                         hist + static_cast<std::size_t>(slot_of[k]) * hw);
                    wall_results.emplace_back();
                    if (auto& d = sc.deepest; tw.overlap > d.fraction * ra)
                        d = {tw.overlap / ra, a, touch_wall[k]};
                    const double arm_i = ra - tw.overlap;
                    Vec3 v_rel = va - arm_i * wa.cross(tw.normal);
                    if (!we.still) v_rel -= we.wall->velocity_at(tw.point);
                    const double vn = v_rel.dot(tw.normal);
                    bt.normal.set(c, tw.normal);
                    bt.overlap[c] = tw.overlap;
                    bt.arm_i[c] = arm_i;
                    bt.arm_j[c] = 0;
                    bt.overlap_rate[c] = -vn;
                    bt.v_tangential.set(c, v_rel - vn * tw.normal);
                    bt.omega_relative.set(c, wa);
                    bt.r_eff[c] = ra;
                    bt.m_eff[c] = 1.0 / p.inv_mass[a];
                    bt.inv_inertia_sum[c] = p.inv_inertia[a];
                    if (bt.full()) flush(bi);
                }
            }
            wall_first[b1 - b0] = static_cast<std::uint32_t>(wall_results.size());
        };
        // The forces and torques of the particles [b0, b1), once their pairs and
        // wall contacts are all flushed.
        auto sum_forces = [&](std::size_t b0, std::size_t b1) {
            for (std::size_t a = b0; a < b1; ++a) {
                Vec3 f = Vec3::Zero(), tq = Vec3::Zero();
                for (std::uint32_t k = wall_first[a - b0]; k < wall_first[a - b0 + 1]; ++k) {
                    f += wall_results[k].force;
                    tq += wall_results[k].torque;
                }
                wall_force_[a] = f;
                p.torque[a] = tq + p.torque[a];
            }
            // Gravity, the walls, and the pairs: every pair term of a particle
            // in this range was added by this thread (see above), so the sum
            // is complete here, without another pass of the team.
            add_weight_and_walls(p, wall_force_, gravity, b0, b1);
        };
        // The range in blocks of particles, each done whole while its particles
        // are in cache (in a bed of a million spheres, a pass over the range for
        // the walls and one for the sums read them from memory again): the
        // block's pairs, its wall contacts, then its sums. Once a block's pairs
        // are flushed, each of its particles has all its pair terms: a pair is in
        // the row of its lower index, in this block or an earlier one.
        std::size_t row = first_row;
        for (std::size_t b0 = r.begin; b0 < r.end; b0 += particles_per_block) {
            const std::size_t b1 = std::min(r.end, b0 + particles_per_block);
            // The block's own pairs, in pair order, in stretches between the rows'
            // crossing pairs (at a row's end; none on one thread). Once the batches
            // are flushed, the crossing terms are added: a pair after a row in
            // pair order cannot involve its particle a (it lies in the row of
            // some b > a, and its partner comes after b), so they are still the
            // last of a's terms.
            const std::size_t block_rows = row;
            std::uint32_t from = active_row_[b0];
            for (; row < crossing_.size() && crossing_[row].particle < b1; ++row) {
                const CrossingRow& c = crossing_[row];
                detect(from, first_active(c.particle, c.first));
                from = active_row_[c.particle + 1];
            }
            detect(from, active_row_[b1]);
            wall_contacts(b0, b1);
            for (std::size_t k = 0; k < batches.size(); ++k) flush(k);
            add_crossing(block_rows, row);
            sum_forces(b0, b1);
            // The block's forces are complete and no later pair reads its
            // particles (a pair's partner comes after its owner), so the block
            // takes its second half kick now, its velocities still in cache. A
            // ghost is kicked by its owner's rank.
            if (b0 < kick_end) half_kick(p, b0, std::min(b1, kick_end), 0.5 * dt);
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
    forces_valid_ = true;
    forces_known_below_ = p.next_id();
}

std::uint32_t World::first_crossing(std::size_t a, std::size_t end) const {
    return static_cast<std::uint32_t>(std::lower_bound(nbr_.j.begin() + nbr_.row[a],
                                                       nbr_.j.begin() + nbr_.row[a + 1],
                                                       static_cast<std::uint32_t>(end)) -
                                      nbr_.j.begin());
}

void World::copy_history(const SavedHistory& e, const std::vector<double>& from, std::size_t h,
                         std::vector<SavedHistory>& to, std::vector<double>& to_values) {
    to.push_back({e.key, e.low_is_i, {}, static_cast<std::uint32_t>(to_values.size())});
    to_values.insert(to_values.end(), from.begin() + e.offset,
                     from.begin() + e.offset + static_cast<std::ptrdiff_t>(h));
}

void World::wall_slots_of(const std::vector<std::uint32_t>& which, std::vector<std::uint64_t>& key,
                          std::vector<Vec3>& normal, std::vector<double>& history) const {
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    key.assign(which.size() * wall_slots, empty_slot);
    normal.assign(which.size() * wall_slots, Vec3::Zero());
    history.assign(which.size() * wall_slots * hw, 0.0);
    for (std::size_t k = 0; k < which.size(); ++k) {
        const std::size_t e = wall_entry_[which[k]];
        if (e == no_wall_entry) continue;
        copy_block(wall_key_, e, key, k, wall_slots);
        copy_block(wall_normal_, e, normal, k, wall_slots);
        copy_block(wall_history_, e, history, k, wall_slots * hw);
    }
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
            for (std::size_t c = first_crossing_row(bounds[static_cast<std::size_t>(u)]);
                 c < crossing_.size() && crossing_[c].particle < end; ++c) {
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
    std::vector<std::uint32_t> listed;
    crossing_row_first_.clear();
    for (const CrossingRow& c : crossing_) {
        crossing_row_first_.push_back(static_cast<std::uint32_t>(listed.size()));
        for (std::uint32_t k = first_active(c.particle, c.first); k < active_row_[c.particle + 1];
             ++k)
            listed.push_back(active_[k]);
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
    crossing_slot_.resize(listed.size());
    std::vector<std::size_t> next(crossing_split_.begin(), crossing_split_.end() - 1);
    for (std::size_t m = 0; m < listed.size(); ++m) {
        const std::size_t s = next[thread_of_j(listed[m])]++;
        crossing_pairs_[s] = listed[m];
        crossing_slot_[m] = static_cast<std::uint32_t>(s);
    }
    crossing_row_of_.resize(listed.size());
    for (std::size_t c = 0; c < crossing_.size(); ++c)
        for (std::uint32_t m = crossing_row_first_[c]; m < crossing_row_first_[c + 1]; ++m)
            crossing_row_of_[crossing_slot_[m]] = static_cast<std::uint32_t>(c);
    crossing_copy_.resize(crossing_.size());
    crossing_term_.resize(listed.size());
    const std::size_t h = static_cast<std::size_t>(models_[0]->history_size());
    crossing_history_.resize(listed.size() * h);
    crossing_touch_.resize(listed.size());
    for (std::size_t s = 0; s < listed.size(); ++s) {
        const std::size_t q = crossing_pairs_[s];
        std::copy_n(pair_history_.begin() + static_cast<std::ptrdiff_t>(q * h), h,
                    crossing_history_.begin() + static_cast<std::ptrdiff_t>(s * h));
        crossing_touch_[s] = pair_touching_[q];
    }
    crossing_listed_at_ = prune_count_;
}

void World::return_crossing_history() {
    const std::size_t h =
        models_.empty() ? 0 : static_cast<std::size_t>(models_[0]->history_size());
    for (std::size_t s = 0; s < crossing_pairs_.size(); ++s) {
        const std::size_t q = crossing_pairs_[s];
        std::copy_n(crossing_history_.begin() + static_cast<std::ptrdiff_t>(s * h), h,
                    pair_history_.begin() + static_cast<std::ptrdiff_t>(q * h));
        pair_touching_[q] = crossing_touch_[s];
    }
    crossing_pairs_.clear();
    crossing_row_of_.clear();
    crossing_history_.clear();
    crossing_touch_.clear();
    crossing_split_.clear();
    crossing_listed_at_ = ~std::uint64_t{0};  // listed again by the next contact stage
}

void World::prepare_checkpoint() {
    if (!forces_valid_) return;  // nothing has run yet: the first step builds everything
    rebuild();
}

// A world's state as a checkpoint keeps it: particles, pair history by particle
// ids, wall slots per particle, the walls' own states.
struct World::State {
    double time = 0, dt = 0;
    std::uint64_t steps = 0;
    bool forces = false;
    Particles p;
    std::vector<SavedHistory> saved;
    std::vector<double> saved_values;
    std::vector<std::uint64_t> wall_key;
    std::vector<Vec3> wall_normal;
    std::vector<double> wall_history;
    std::vector<std::string> walls;

    static constexpr const char* magic = "sinterdem world state 1";

    std::string bytes() const {
        ByteWriter w;
        w.str(magic);
        w.pod(time);
        w.pod(steps);
        w.pod(dt);
        w.pod(static_cast<std::uint8_t>(forces));
        p.write(w);
        w.pod(p.next_id());
        w.vec(saved);
        w.vec(saved_values);
        w.vec(wall_key);
        w.vec(wall_normal);
        w.vec(wall_history);
        w.pod(static_cast<std::uint64_t>(walls.size()));
        for (const auto& s : walls) w.str(s);
        return w.bytes();
    }

    // hw: wall history per slot of this world's laws.
    static State read(const std::string& bytes, const std::string& what, std::size_t hw) {
        ByteReader r(bytes, what);
        if (r.str() != magic) r.fail("not a sinterdem world state of this version");
        State s;
        s.time = r.pod<double>();
        s.steps = r.pod<std::uint64_t>();
        s.dt = r.pod<double>();
        s.forces = r.pod<std::uint8_t>() != 0;
        s.p = Particles::read(r);
        s.p.set_next_id(r.pod<std::uint32_t>());
        const std::size_t n = s.p.size();
        s.saved = r.vec<SavedHistory>();
        s.saved_values = r.vec<double>();
        s.wall_key = r.vec<std::uint64_t>();
        s.wall_normal = r.vec<Vec3>();
        s.wall_history = r.vec<double>();
        if (s.wall_key.size() != n * wall_slots || s.wall_normal.size() != n * wall_slots ||
            s.wall_history.size() != n * wall_slots * hw)
            r.fail("wall contact history does not match the particles or the contact law");
        const auto n_walls = r.pod<std::uint64_t>();
        if (n_walls > bytes.size()) r.fail("a length is larger than the file");
        for (std::uint64_t k = 0; k < n_walls; ++k) s.walls.push_back(r.str());
        if (!r.done()) r.fail("unexpected bytes at the end");
        return s;
    }
};

std::string World::save_state() {
    // A decomposed world saves the particles this rank owns (they come first
    // after a rebuild, which prepare_checkpoint made) and the pair histories
    // that involve one of them; merge_states joins the ranks' states.
    State s;
    s.time = time;
    s.steps = steps;
    s.dt = dt;
    s.forces = forces_valid_;
    const std::size_t n = owned_end();
    std::vector<std::uint32_t> own(n);
    std::iota(own.begin(), own.end(), 0u);
    s.p = particles.pick(own);
    // Pair history by particle ids (the list itself is rebuilt on loading).
    save_pair_history();
    if (ghosts_ > 0) forget_foreign_history();
    s.saved.swap(saved_);
    s.saved_values.swap(saved_values_);
    history_saved_ = false;
    saved_.clear();
    saved_values_.clear();
    resize_per_particle();
    // Wall slots per particle (the format does not depend on the pool).
    wall_slots_of(own, s.wall_key, s.wall_normal, s.wall_history);
    for (const auto& wall : walls_) s.walls.push_back(wall.wall->save_state());
    return s.bytes();
}

std::string World::merge_states(const std::vector<std::string>& states) const {
    require(!states.empty(), "merge_states: no state");
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    const std::size_t h = static_cast<std::size_t>(models_[0]->history_size());
    std::vector<State> parts;
    std::size_t entries = 0;
    for (std::size_t k = 0; k < states.size(); ++k) {
        parts.push_back(State::read(states[k], "state of rank " + std::to_string(k), hw));
        entries += parts.back().saved.size();
    }
    State out;
    out.time = parts[0].time;
    out.steps = parts[0].steps;
    out.dt = parts[0].dt;
    out.forces = parts[0].forces;
    out.walls = parts[0].walls;
    auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
    KeyIndex seen(entries);
    std::uint32_t next_id = 0;
    for (const State& s : parts) {
        out.p.append(s.p);
        next_id = std::max(next_id, s.p.next_id());
        append(out.wall_key, s.wall_key);
        append(out.wall_normal, s.wall_normal);
        append(out.wall_history, s.wall_history);
        // A pair across two ranks was saved by both (the same history up to
        // rounding): the first is kept.
        for (const SavedHistory& e : s.saved) {
            if (seen.find(e.key) != KeyIndex::not_found) continue;
            seen.insert(e.key, 0);
            copy_history(e, s.saved_values, h, out.saved, out.saved_values);
        }
    }
    out.p.set_next_id(next_id);
    return out.bytes();
}

void World::load_state(const std::string& bytes, const std::string& what) {
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    State s = State::read(bytes, what, hw);
    if (s.walls.size() != walls_.size())
        throw InputError(what + ": the case has another number of walls");
    time = s.time;
    steps = s.steps;
    dt = s.dt;
    particles = std::move(s.p);
    const std::size_t n = particles.size();
    saved_ = std::move(s.saved);
    saved_values_ = std::move(s.saved_values);
    history_saved_ = true;
    wall_key_ = std::move(s.wall_key);
    wall_normal_ = std::move(s.wall_normal);
    wall_history_ = std::move(s.wall_history);
    wall_entry_.resize(n);
    std::iota(wall_entry_.begin(), wall_entry_.end(), 0u);  // one entry each until the rebuild
    for (std::size_t k = 0; k < walls_.size(); ++k) walls_[k].wall->load_state(s.walls[k]);
    wall_force_.assign(n, Vec3::Zero());
    ghosts_ = 0;
    ghost_begin_ = 0;
    // Every rank loaded the whole state: each keeps its own particles.
    if (decomposition) decomposition->keep_owned(*this);
    if (s.forces) {
        rebuild();  // the same lists as the saving run built in prepare_checkpoint()
        forces_valid_ = true;
    } else {
        forces_valid_ = false;
        saved_.clear();
        saved_values_.clear();
        history_saved_ = false;
    }
}

double World::kinetic_energy() const {
    const auto& p = particles;
    double e = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (!is_ghost(i))
            e += 0.5 * (p.v[i].squaredNorm() / p.inv_mass[i] +
                        p.omega[i].squaredNorm() / p.inv_inertia[i]);
    return e;
}

}  // namespace sinterdem
