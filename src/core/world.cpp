#include "core/world.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <utility>

#include "core/error.hpp"
#include "core/key_index.hpp"
#include "core/serial.hpp"
#include "core/thread_ranges.hpp"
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
    note_reach();
    forces_valid_ = false;
}

void World::note_reach() {
    reach_ = 0;
    for (const auto& m : models_) reach_ = std::max(reach_, m->reach());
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
    note_reach();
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
    advance(false);
}

void World::run(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) advance(k + 1 < n);
}

bool World::can_drift_ahead() const {
    // The next step's insert_delete hooks would see the particles a drift
    // ahead, as would this step's observers and health check; a decomposition
    // updates its ghosts from the owners' drift in the neighbours stage.
    return insert_delete_stage.empty() && observe_stage.empty() && decomposition == nullptr &&
           !(health_every > 0 && (steps + 1) % static_cast<std::uint64_t>(health_every) == 0);
}

void World::advance(bool may_drift_ahead) {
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
    // Taken by the last contact stage, or now. (A wall's motion reads no particle.)
    if (!std::exchange(drifted_ahead_, false)) timed(Stage::kick_drift, &World::kick_drift);
    lists_fresh_ = false;  // the particles moved: fresh again only if neighbours rebuilds
    timed(Stage::neighbours, &World::neighbours);
    drift_ahead_ = may_drift_ahead && can_drift_ahead();
    timed(Stage::contacts, &World::contacts_and_kick);
    drifted_ahead_ = std::exchange(drift_ahead_, false);
    if (drifted_ahead_) lists_fresh_ = false;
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

bool World::any_pair_too_deep() const {
    const auto& p = particles;
    const std::uint32_t* const pi = nbr_.i.data();
    const std::uint32_t* const pj = nbr_.j.data();
    const double* const x = p.x.data()->data();
    const double* const r = p.radius.data();
    const double limit = max_overlap;
    // overlap / min(R_a, R_b) > limit where |x_a - x_b| < R_a + R_b - limit min(R_a, R_b):
    // compared squared, where that reach is positive (a NaN place compares false).
    bool deep = false;
    for (std::size_t q = 0; q < nbr_.pairs(); ++q) {
        const std::size_t a = pi[q], b = pj[q];
        const double dx = x[3 * a] - x[3 * b], dy = x[3 * a + 1] - x[3 * b + 1],
                     dz = x[3 * a + 2] - x[3 * b + 2];
        const double reach = r[a] + r[b] - limit * std::min(r[a], r[b]);
        deep |= reach > 0 && dx * dx + dy * dy + dz * dz < reach * reach;
    }
    return deep;
}

void World::check_health() const {
    const auto& p = particles;
    const auto& id = p.cold.id;
    double worst = 0;
    std::size_t worst_pair = 0;
    // Every listed pair: one apart has no overlap, and the flags of the
    // crossing pairs are elsewhere while they are listed. The deepest is
    // sought only when one is too deep: that test takes no root or division.
    if (any_pair_too_deep())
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
            << "%, run.max_overlap) at " << point_text(deepest_wall_.at)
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
    const DriftMeasure m = drift_measure();
    start_drift_measure(nt, m);
    // Each thread takes the range it had in the contact stage, whose forces and
    // velocities it wrote last (in its cache, not the other core's).
    guarded_ranges_of(particle_bounds(n), [&](Range r, int t) {
        half_kick(p, r.begin, r.end, h);
        drift_and_measure(m, r.begin, r.end, drift_of_[static_cast<std::size_t>(t)],
                          speed_of_[static_cast<std::size_t>(t)]);
    });
    take_drift_measure();
}

World::DriftMeasure World::drift_measure() const {
    const bool known = x_at_rebuild_.size() >= owned_end();
    return {known ? &x_at_rebuild_ : nullptr,
            known && !inv_margin2_.empty() ? inv_margin2_.data() : nullptr, pruned_list_};
}

void World::start_drift_measure(int ranges, const DriftMeasure& m) {
    drift_of_.assign(static_cast<std::size_t>(std::max(ranges, 1)), 0.0);
    speed_of_.assign(drift_of_.size(), m.with_speed ? 0.0 : HUGE_VAL);
}

void World::drift_and_measure(const DriftMeasure& m, std::size_t b0, std::size_t b1, double& worst,
                              double& fastest) {
    double speed2 = 0;
    worst = std::max(worst, drift(particles, b0, b1, dt, m.reference, m.inv_margin2,
                                  m.with_speed ? &speed2 : nullptr));
    if (m.with_speed) fastest = std::max(fastest, speed2);
}

void World::take_drift_measure() {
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
        need = max_drift_ + wall_moved > 0.5 * skin ||
               (rebuild_every_max > 0 && (steps + 1) % rebuild_every_max == 0);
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
    step_at_prune_ = steps;
    ++prune_count_;
    // The checked pairs until now, whose places the histories have (the two
    // buffers keep their room from prune to prune).
    std::vector<std::uint32_t>& before = previous_active_;
    before.swap(active_);
    active_.clear();
    if (!pruned_list_) {
        check_every_pair();
        move_histories(before);
        return;
    }
    // Room for every listed pair, here and in the arrays by place: a pruned
    // list that grows then never moves them (pages a vector reserves are not
    // resident until written; moving the histories raised the 1.1M bed's peak
    // memory by a fifth).
    active_.reserve(nbr_.pairs());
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
            const double reach = p.radius[a] + p.radius[b] + reach_ + f * (ma + mb);
            if ((p.x[a] - p.x[b]).squaredNorm() < reach * reach) active_.push_back(q);
        }
    }
    active_row_[n] = static_cast<std::uint32_t>(active_.size());
    for (auto* v : {&checked_i_, &checked_j_}) {
        v->clear();
        v->reserve(nbr_.pairs());
        v->resize(active_.size());
    }
    for (std::size_t k = 0; k < active_.size(); ++k) {
        checked_i_[k] = nbr_.i[active_[k]];
        checked_j_[k] = nbr_.j[active_[k]];
    }
    move_histories(before);
    prune_drift_ = 0;
}

void World::move_histories(const std::vector<std::uint32_t>& before) {
    if (before == active_) return;
    const std::size_t h = pair_history_size();
    pair_history_.reserve(nbr_.pairs() * h);  // see prune_pairs
    pair_touching_.reserve(nbr_.pairs());
    if (before.empty()) {  // after a rebuild: restore_pair_history fills them
        pair_history_.assign(active_.size() * h, 0.0);
        pair_touching_.assign(active_.size(), 0);
        return;
    }
    // In place, not into new arrays beside the old (which raised the 1.1M
    // bed's peak by a third). Both lists are in pair order, and so is the
    // move: the histories that go to a lower place move in place order, then
    // those that go up in reverse order, and none overwrites one yet to move.
    // A newly checked pair starts apart. A pair checked before and not now has
    // ended (it could not touch since the last step): its history goes, as the
    // contact stage would have cleared it at its next look.
    if (active_.size() > before.size()) {
        pair_history_.resize(active_.size() * h, 0.0);
        pair_touching_.resize(active_.size(), 0);
    }
    auto move = [&](std::size_t from, std::size_t k) {
        std::copy_n(pair_history_.begin() + static_cast<std::ptrdiff_t>(from * h), h,
                    pair_history_.begin() + static_cast<std::ptrdiff_t>(k * h));
        pair_touching_[k] = pair_touching_[from];
    };
    for (std::size_t k = 0, old = 0; k < active_.size(); ++k) {
        while (old < before.size() && before[old] < active_[k]) ++old;
        if (old < before.size() && before[old] == active_[k] && old > k) move(old, k);
    }
    for (std::size_t k = active_.size(), old = before.size(); k-- > 0;) {
        while (old > 0 && before[old - 1] > active_[k]) --old;
        if (old > 0 && before[old - 1] == active_[k]) {
            if (old - 1 < k) move(old - 1, k);
        } else if (k < before.size()) {
            // No slot still to be read lies here (see above); those past the
            // old end are zero already.
            std::fill_n(pair_history_.begin() + static_cast<std::ptrdiff_t>(k * h), h, 0.0);
            pair_touching_[k] = 0;
        }
    }
    pair_history_.resize(active_.size() * h);
    pair_touching_.resize(active_.size());
}

void World::check_every_pair() {
    checked_i_.clear();  // nbr_.i and nbr_.j serve
    checked_j_.clear();
    active_.resize(nbr_.pairs());
    std::iota(active_.begin(), active_.end(), 0u);
    active_row_.assign(nbr_.row.begin(), nbr_.row.end());
    active_row_.resize(particles.size() + 1, nbr_.row.empty() ? 0u : nbr_.row.back());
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
    const std::size_t h = pair_history_size();
    const std::size_t rows = active_row_.empty() ? 0 : active_row_.size() - 1;
    history_saved_ = true;
    if (h == 0 || active_.empty()) return;
    const auto& id = particles.cold.id;
    // Each thread saves the pairs of its contact range's rows, whose histories
    // its contact stage wrote (in its cache, not the other core's), into lists
    // of its own; the lists are joined in pair order, the same list as one
    // thread's. (In the charging case on two threads the saves were a serial
    // 2% of the run.)
    const std::vector<std::size_t> bounds = particle_bounds(rows);
    const std::size_t ranges = bounds.size() - 1;
    std::vector<std::vector<SavedHistory>> part_saved(ranges);
    std::vector<std::vector<double>> part_values(ranges);
    guarded_ranges_of(bounds, [&](Range r, int t) {
        std::vector<SavedHistory> mine;  // filled apart: see build_wall_candidates
        std::vector<double> values;
        for (std::size_t k = active_row_[r.begin]; k < active_row_[r.end]; ++k) {
            const double* v = &pair_history_[k * h];
            if (std::all_of(v, v + h, [](double e) { return e == 0.0; })) continue;
            const std::uint32_t a = id[checked_i()[k]], b = id[checked_j()[k]];
            mine.push_back(
                {SavedHistory::key_of(a, b), a < b, {}, static_cast<std::uint32_t>(values.size())});
            values.insert(values.end(), v, v + h);
        }
        part_saved[static_cast<std::size_t>(t)] = std::move(mine);
        part_values[static_cast<std::size_t>(t)] = std::move(values);
    });
    for (std::size_t t = 0; t < ranges; ++t) {
        const auto base = static_cast<std::uint32_t>(saved_values_.size());
        for (SavedHistory e : part_saved[t]) {
            e.offset += base;
            saved_.push_back(e);
        }
        saved_values_.insert(saved_values_.end(), part_values[t].begin(), part_values[t].end());
    }
}

void World::restore_pair_history() {
    // Into the checked pairs' places (prune_pairs has listed them, each with
    // zero history): a pair the pruned list leaves out cannot touch, and the
    // pruning would drop its history.
    const std::size_t h = pair_history_size();
    const auto& id = particles.cold.id;
    // Saved history e goes to the pair at place k (a key saved twice: the first counts).
    auto restore = [&](std::size_t k, const SavedHistory& e) {
        if (pair_touching_[k]) return;
        const std::uint32_t a = id[checked_i()[k]], b = id[checked_j()[k]];
        const double sign = (e.low_is_i == (a < b)) ? 1.0 : -1.0;
        for (std::size_t v = 0; v < h; ++v)
            pair_history_[k * h + v] = sign * saved_values_[e.offset + v];
        pair_touching_[k] = 1;
    };
    std::uint32_t max_id = 0;
    for (const std::uint32_t v : id) max_id = std::max(max_id, v);
    const bool any = h > 0 && !saved_.empty();
    if (any && max_id <= 8 * id.size() + 1024) {
        // Each saved history finds its pair: the particles' places by id, then
        // the partner in the checked row of the lower place (a row is sorted
        // by partner). One lookup per saved history, a touching pair, instead
        // of a hash lookup per listed pair, most of which find nothing.
        const std::vector<std::uint32_t>& partner = checked_j();
        constexpr std::uint32_t absent = 0xffffffffu;
        std::vector<std::uint32_t> place(std::size_t{max_id} + 1, absent);
        for (std::size_t a = 0; a < id.size(); ++a) place[id[a]] = static_cast<std::uint32_t>(a);
        // The lookups (most of the cost) in chunks on the team, then the
        // histories moved in the saved order, so that the first still counts.
        std::vector<std::uint32_t> target(saved_.size(), absent);
        const int nt = team(id.size());
        const std::size_t chunks = chunks_for(nt);
        for_each_chunk(saved_.size(), nt, chunks, [&](Range range, std::size_t) {
            for (std::size_t k = range.begin; k < range.end; ++k) {
                const std::uint32_t low = saved_[k].low_id(), high = saved_[k].high_id();
                if (low > max_id || high > max_id) continue;
                const std::uint32_t p = place[low], r = place[high];
                if (p == absent || r == absent) continue;
                const std::uint32_t i = std::min(p, r), j = std::max(p, r);
                const auto row_begin = partner.begin() + active_row_[i],
                           row_end = partner.begin() + active_row_[i + 1];
                const auto at = std::lower_bound(row_begin, row_end, j);
                if (at != row_end && *at == j)
                    target[k] = static_cast<std::uint32_t>(at - partner.begin());
            }
        });
        for (std::size_t k = 0; k < saved_.size(); ++k)
            if (target[k] != absent) restore(target[k], saved_[k]);
    } else if (any) {
        // Ids far beyond the particles' count (many removed): by key.
        KeyIndex by_key(saved_.size());
        for (std::size_t k = 0; k < saved_.size(); ++k)
            by_key.insert(saved_[k].key, static_cast<std::uint32_t>(k));
        for (std::size_t k = 0; k < active_.size(); ++k) {
            const std::uint32_t a = id[checked_i()[k]], b = id[checked_j()[k]];
            const std::uint32_t e = by_key.find(SavedHistory::key_of(a, b));
            if (e != KeyIndex::not_found) restore(k, saved_[e]);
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
    lists_fresh_ = false;
}

void World::rebuild() {
    const auto t0 = std::chrono::steady_clock::now();
    save_pair_history();
    // The list's history now lives in saved_ until restore_pair_history() fills
    // the new list's: freeing it here lowers the peak memory of a rebuild.
    std::vector<double>().swap(pair_history_);
    std::vector<std::uint8_t>().swap(pair_touching_);
    active_.clear();  // of the old list: the new one's checked pairs start with none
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
    const CellGrid grid = make_grid(p.x, 2 * r_max + reach_ + skin);
    auto order = cell_order(p.x, grid);
    if (ghosts_ > 0) {
        // Owned particles first and ghosts last, each in cell order.
        const std::size_t owned = ghost_begin_;
        std::stable_partition(order.begin(), order.end(),
                              [owned](std::uint32_t k) { return k < owned; });
    }
    p.permute(order);
    permute_blocks(wall_entry_, 1, order);
    if (margins_to_load_.size() == order.size()) permute_blocks(margins_to_load_, 1, order);
    if (decomposition) decomposition->permuted(order);
    set_margins(0);
    nbr_.build(p, grid, skin, threads, owned_end(), margin_, reach_);
    build_wall_candidates();
    x_at_rebuild_ = p.x;
    n_at_rebuild_ = p.size();
    prune_after_rebuild();
    restore_pair_history();
    for (auto& w : walls_) w.wall->mark_rebuilt();
    ++rebuilds_;
    lists_fresh_ = true;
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
    // A loaded state's margins are those its lists were built with (from the
    // speeds of that step's half kick, not the state's own).
    const bool loaded = margins_to_load_.size() == p.size();
    for (std::size_t a = from; a < p.size(); ++a) {
        const double m =
            loaded ? margins_to_load_[a] : std::clamp(p.v[a].norm() * skin_lookahead, base, cap);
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
    lists_fresh_ = false;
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
    const Vec3 widen = Vec3::Constant(r_max + r_new + reach_ + m_max + m_new);
    lo -= widen;
    hi += widen;
    std::vector<NeighbourList::Pair> added;
    for (std::size_t b = 0; b < n; ++b) {
        const Vec3& xb = x_at_rebuild_[b];
        if ((xb.array() < lo.array()).any() || (xb.array() > hi.array()).any()) continue;
        for (std::size_t k = std::max(n0, b + 1); k < n; ++k) {
            const double reach = p.radius[b] + p.radius[k] + reach_ + margin_of(b) + margin_of(k);
            if ((xb - x_at_rebuild_[k]).squaredNorm() < reach * reach)
                added.push_back({static_cast<std::uint32_t>(b), static_cast<std::uint32_t>(k)});
        }
    }
    // Each old pair's place in the checked list, where its history is (its
    // index when every pair is checked).
    constexpr std::uint32_t unchecked = 0xffffffffu;
    std::vector<std::uint32_t> place_of;
    if (pruned_list_) {
        place_of.assign(nbr_.pairs(), unchecked);
        for (std::size_t k = 0; k < active_.size(); ++k)
            place_of[active_[k]] = static_cast<std::uint32_t>(k);
    }
    auto place = [&](std::uint32_t q) { return pruned_list_ ? place_of[q] : q; };
    std::vector<std::uint32_t> old_of;
    nbr_.add_pairs(std::move(added), n, old_of);
    // The histories by the new list's pair index.
    const std::size_t h = pair_history_size();
    std::vector<double> history(old_of.size() * h, 0.0);
    std::vector<std::uint8_t> touching(old_of.size(), 0);
    for (std::size_t q = 0; q < old_of.size(); ++q) {
        if (old_of[q] == NeighbourList::new_pair || place(old_of[q]) == unchecked) continue;
        const std::size_t k = place(old_of[q]);
        std::copy_n(pair_history_.begin() + static_cast<std::ptrdiff_t>(k * h), h,
                    history.begin() + static_cast<std::ptrdiff_t>(q * h));
        touching[q] = pair_touching_[k];
    }
    pair_history_.swap(history);
    pair_touching_.swap(touching);
    check_every_pair();
    // The new particles' wall candidates, and a pool entry for each that has some.
    note_wall_bounds();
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
    list_wall_particles(n0);  // the old particles keep their candidates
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
    const Vec3& x = particles.x[a];
    // A sphere reaches reach_ beyond its surface (contact_reach): to the
    // walls it is that much larger.
    const double r_reach = particles.radius[a] + reach_;
    const double range = r_reach + own_skin;
    for (std::size_t w = 0; w < walls_.size(); ++w) {
        // Outside the wall's box by more than the range: no candidates (an
        // infinite box's distance is zero).
        if (box_distance2(x, walls_[w].lo, walls_[w].hi) > range * range) continue;
        walls_[w].wall->candidates(x, r_reach, own_skin, feature);
        wall.resize(feature.size(), static_cast<std::uint32_t>(w));
    }
}

void World::list_wall_particles(std::size_t from) {
    // The list is ascending: the entries of [from, n) are its end.
    wall_particles_.erase(std::lower_bound(wall_particles_.begin(), wall_particles_.end(), from),
                          wall_particles_.end());
    for (std::size_t a = from; a + 1 < wall_row_.size(); ++a)
        if (wall_row_[a] < wall_row_[a + 1])
            wall_particles_.push_back(static_cast<std::uint32_t>(a));
}

void World::note_wall_bounds() {
    for (auto& w : walls_) w.wall->bounds(w.lo, w.hi);
}

void World::build_wall_candidates() {
    note_wall_bounds();
    const std::size_t n = particles.size();
    const int nt = team(n);
    // Several chunks per thread, taken as the threads come free: the spheres
    // near the walls crowd one part of the order (a pour's heap on the pipe),
    // so one range per thread left one thread with most of the searches.
    const std::size_t chunks = chunks_for(nt);
    std::vector<std::vector<std::uint32_t>> part_wall(chunks), part_feature(chunks);
    std::vector<std::uint32_t> count(n, 0);
    for_each_chunk(n, nt, chunks, [&](Range r, std::size_t chunk) {
        // The chunk's lists are its own until it is done: part_wall's vectors
        // lie side by side, and each push writes its vector's end, so through
        // part_wall[chunk] the two cores wrote one cache line in turn (in the
        // charging case each of two threads took longer over its half of the
        // particles than one thread over all of them).
        std::vector<std::uint32_t> ow, of;
        for (std::size_t a = r.begin; a < r.end; ++a) {
            const std::size_t before = of.size();
            wall_candidates_of(a, of, ow);
            count[a] = static_cast<std::uint32_t>(of.size() - before);
        }
        part_wall[chunk] = std::move(ow);
        part_feature[chunk] = std::move(of);
    });
    wall_row_.assign(n + 1, 0);
    for (std::size_t a = 0; a < n; ++a) wall_row_[a + 1] = wall_row_[a] + count[a];
    compact_wall_slots(count);
    // The particles may have been reordered and some have left the walls: only
    // the new candidates' wall forces are written by the next contact stage.
    std::fill(wall_force_.begin(), wall_force_.end(), Vec3::Zero());
    list_wall_particles(0);
    wall_cand_wall_.clear();
    wall_cand_feature_.clear();
    for (std::size_t c = 0; c < chunks; ++c) {
        wall_cand_wall_.insert(wall_cand_wall_.end(), part_wall[c].begin(), part_wall[c].end());
        wall_cand_feature_.insert(wall_cand_feature_.end(), part_feature[c].begin(),
                                  part_feature[c].end());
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
    if (touches.size() > slot_of.size()) too_many_touches(a, touches.size());
    auto key_of = [&](std::size_t k) {
        return std::uint64_t(touch_wall[k]) << 32 | touches[k].feature;
    };
    // The slots s for which is(s) holds, one bit each: the loops over the
    // slots without a branch per slot (each break on a match was a branch on
    // data, mispredicted in turn).
    auto slots_where = [&](auto&& is) {
        unsigned m = 0;
        for (int s = 0; s < wall_slots; ++s) m |= static_cast<unsigned>(is(s)) << s;
        return m;
    };
    auto lowest = [](unsigned m) { return __builtin_ctz(m); };
    unsigned used = 0;
    for (std::size_t k = 0; k < touches.size(); ++k) {
        const std::uint64_t key = key_of(k);
        const unsigned free = slots_where([&](int s) { return keys[s] == key; }) & ~used;
        slot_of[k] = free != 0 ? lowest(free) : -1;
        used |= free & (0u - free);  // its lowest bit
    }
    for (std::size_t k = 0; k < touches.size(); ++k) {
        if (slot_of[k] >= 0) continue;
        const auto wall = static_cast<std::uint64_t>(touch_wall[k]);
        for (unsigned m = slots_where([&](int s) {
                              return keys[s] != empty_slot && (keys[s] >> 32) == wall;
                          }) &
                          ~used;
             m != 0; m &= m - 1) {
            const int s = lowest(m);
            if (slot_normal[s].dot(touches[k].normal) > history_transfer_cos) {
                slot_of[k] = s;
                used |= 1u << s;
                keys[s] = key_of(k);
                break;
            }
        }
    }
    for (unsigned m = slots_where([&](int s) { return keys[s] != empty_slot; }) & ~used; m != 0;
         m &= m - 1) {
        const int s = lowest(m);
        keys[s] = empty_slot;
        std::fill(hist + s * hw, hist + (s + 1) * hw, 0.0);
    }
    unsigned empty = slots_where([&](int s) { return keys[s] == empty_slot; });
    for (std::size_t k = 0; k < touches.size(); ++k) {
        if (slot_of[k] < 0) {
            if (empty == 0) too_many_touches(a, touches.size());
            const int s = lowest(empty);
            empty &= empty - 1;
            keys[s] = key_of(k);
            slot_of[k] = s;
        }
        slot_normal[slot_of[k]] = touches[k].normal;
    }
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
    std::vector<double> margin;  // by particle, with margins by speed (else empty)
    std::vector<std::string> walls;

    static constexpr const char* magic = "sinterdem world state 2";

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
        w.vec(margin);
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
        s.margin = r.vec<double>();
        if (!s.margin.empty() && s.margin.size() != n)
            r.fail("the particles' margins do not match the particles");
        for (double m : s.margin)
            if (!(m > 0 && std::isfinite(m)))
                r.fail("a particle's margin is not a positive number");
        const auto n_walls = r.pod<std::uint64_t>();
        if (n_walls > bytes.size()) r.fail("a length is larger than the file");
        for (std::uint64_t k = 0; k < n_walls; ++k) s.walls.push_back(r.str());
        if (!r.done()) r.fail("unexpected bytes at the end");
        return s;
    }
};

std::string World::save_state() {
    // A decomposed world saves the particles this rank owns (they come first
    // after a rebuild: see lists_fresh) and the pair histories that involve
    // one of them; merge_states joins the ranks' states.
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
    if (margin_.size() == particles.size())
        s.margin.assign(margin_.begin(), margin_.begin() + static_cast<std::ptrdiff_t>(n));
    for (const auto& wall : walls_) s.walls.push_back(wall.wall->save_state());
    return s.bytes();
}

std::string World::merge_states(const std::vector<std::string>& states) const {
    require(!states.empty(), "merge_states: no state");
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    const std::size_t h = pair_history_size();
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
        append(out.margin, s.margin);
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

// What a state must agree with before it is loaded: this world's time step,
// a time that is its steps' (within the rounding of a sum of steps), finite
// histories and normals. (The particles are checked as they are read.)
void World::check_loaded(const State& s, const std::string& what) const {
    char text[160];
    if (s.dt != dt) {
        std::snprintf(text, sizeof text, ": its time step is %.17g s, the case's %.17g s", s.dt,
                      dt);
        throw InputError(what + text);
    }
    const double expected = static_cast<double>(s.steps) * dt;
    if (!(std::isfinite(s.time) && s.time >= 0 &&
          std::abs(s.time - expected) <= 1e-6 * expected + 0.5 * dt)) {
        std::snprintf(text, sizeof text, ": its time %.17g s is not that of its %llu steps of %g s",
                      s.time, static_cast<unsigned long long>(s.steps), dt);
        throw InputError(what + text);
    }
    auto finite = [](const auto& values) {
        for (const auto& v : values)
            if (!std::isfinite(static_cast<double>(v))) return false;
        return true;
    };
    for (const Vec3& n : s.wall_normal)
        if (!n.allFinite()) throw InputError(what + ": a wall contact normal is not finite");
    if (!finite(s.saved_values) || !finite(s.wall_history))
        throw InputError(what + ": a contact history value is not a finite number");
    const std::size_t h = pair_history_size();
    for (const SavedHistory& e : s.saved)
        if (e.low_id() >= e.high_id() || e.offset % std::max<std::size_t>(h, 1) != 0 ||
            e.offset + h > s.saved_values.size())
            throw InputError(what + ": a pair contact history does not match its pair or values");
}

void World::load_state(const std::string& bytes, const std::string& what) {
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    State s = State::read(bytes, what, hw);
    if (s.walls.size() != walls_.size())
        throw InputError(what + ": the case has another number of walls");
    // Each saved pair keeps the history of this world's law, h doubles (the
    // wall slots' check above misses a law change in a case without walls).
    const std::size_t h = pair_history_size();
    if (s.saved_values.size() != s.saved.size() * h)
        throw InputError(what +
                         ": its pair contact histories do not match the contact law (another "
                         "effect, or rolling_friction.at_rest, since it was written?)");
    check_loaded(s, what);
    time = s.time;
    steps = s.steps;
    dt = s.dt;
    drifted_ahead_ = false;  // the state is of `time`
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
        // Saved while lists_fresh(): the same order and lists as the saving run's last rebuild.
        margins_to_load_ = std::move(s.margin);
        rebuild();
        margins_to_load_.clear();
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
