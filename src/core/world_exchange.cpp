// The World's side of a domain decomposition (decomposition.hpp): particles
// packed with their contact history for another rank, ghosts appended and
// dropped, and the view of the whole bed that rank 0 shows its observers.
#include <algorithm>

#include "core/error.hpp"
#include "core/key_index.hpp"
#include "core/serial.hpp"
#include "core/world.hpp"

namespace sinterdem {

std::vector<std::string> World::pack_particles(const std::vector<std::vector<std::uint32_t>>& lists,
                                               bool with_wall_history) const {
    // The saved pair histories by particle id (each pair under both its ids).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> by_id;
    by_id.reserve(2 * saved_.size());
    for (std::size_t e = 0; e < saved_.size(); ++e) {
        by_id.emplace_back(saved_[e].low_id(), static_cast<std::uint32_t>(e));
        by_id.emplace_back(saved_[e].high_id(), static_cast<std::uint32_t>(e));
    }
    std::sort(by_id.begin(), by_id.end());
    const std::size_t h = pair_history_size();
    const auto& p = particles;
    std::vector<std::string> out;
    for (const auto& which : lists) {
        ByteWriter w;
        p.pick(which).write(w);
        w.pod(static_cast<std::uint8_t>(with_wall_history));
        if (with_wall_history) {
            std::vector<std::uint64_t> key;
            std::vector<Vec3> normal;
            std::vector<double> history;
            wall_slots_of(which, key, normal, history);
            w.vec(key);
            w.vec(normal);
            w.vec(history);
        }
        // The pair histories that involve a packed particle, each once.
        std::vector<std::uint32_t> entries;
        for (std::uint32_t k : which) {
            const std::uint32_t id = p.cold.id[k];
            auto it = std::lower_bound(by_id.begin(), by_id.end(), std::make_pair(id, 0u));
            for (; it != by_id.end() && it->first == id; ++it) entries.push_back(it->second);
        }
        std::sort(entries.begin(), entries.end());
        entries.erase(std::unique(entries.begin(), entries.end()), entries.end());
        std::vector<SavedHistory> saved;
        std::vector<double> values;
        for (std::uint32_t e : entries) copy_history(saved_[e], saved_values_, h, saved, values);
        w.vec(saved);
        w.vec(values);
        out.push_back(w.bytes());
    }
    return out;
}

void World::append_particles(const std::string& bytes, bool as_ghosts, const std::string& what) {
    require(as_ghosts || ghosts_ == 0, "append_particles: owned particles go before the ghosts");
    ByteReader r(bytes, what);
    auto& p = particles;
    const Particles in = Particles::read(r);
    const std::size_t n = in.size();
    const std::size_t hw = static_cast<std::size_t>(history_stride());
    const std::size_t h = pair_history_size();
    resize_per_particle();
    if (as_ghosts && ghosts_ == 0) ghost_begin_ = p.size();
    p.append(in);
    wall_force_.resize(p.size(), Vec3::Zero());
    if (r.pod<std::uint8_t>() != 0) {
        const auto key = r.vec<std::uint64_t>();
        const auto normal = r.vec<Vec3>();
        const auto history = r.vec<double>();
        if (key.size() != n * wall_slots || normal.size() != n * wall_slots ||
            history.size() != n * wall_slots * hw)
            r.fail("wall contact history does not match the particles");
        for (std::size_t k = 0; k < n; ++k) {
            const auto first = key.begin() + static_cast<std::ptrdiff_t>(k * wall_slots);
            if (std::all_of(first, first + wall_slots,
                            [](std::uint64_t s) { return s == empty_slot; })) {
                wall_entry_.push_back(no_wall_entry);
                continue;
            }
            wall_entry_.push_back(static_cast<std::uint32_t>(wall_key_.size() / wall_slots));
            wall_key_.insert(wall_key_.end(), first, first + wall_slots);
            wall_normal_.insert(wall_normal_.end(),
                                normal.begin() + static_cast<std::ptrdiff_t>(k * wall_slots),
                                normal.begin() + static_cast<std::ptrdiff_t>((k + 1) * wall_slots));
            wall_history_.insert(
                wall_history_.end(),
                history.begin() + static_cast<std::ptrdiff_t>(k * wall_slots * hw),
                history.begin() + static_cast<std::ptrdiff_t>((k + 1) * wall_slots * hw));
        }
    } else {
        wall_entry_.resize(p.size(), no_wall_entry);
    }
    if (as_ghosts) ghosts_ += n;
    // Pair histories: the sender owned one of the pair, so its history counts;
    // one this rank already saved (it owns the other particle) is kept.
    const auto saved = r.vec<SavedHistory>();
    const auto values = r.vec<double>();
    if (values.size() != saved.size() * h) r.fail("pair history of the wrong size");
    if (!r.done()) r.fail("unexpected bytes at the end");
    KeyIndex have(saved_.size() + saved.size());
    for (std::size_t e = 0; e < saved_.size(); ++e) have.insert(saved_[e].key, 0);
    for (const SavedHistory& e : saved) {
        if (e.offset + h > values.size()) r.fail("pair history out of range");
        if (have.find(e.key) != KeyIndex::not_found) continue;
        have.insert(e.key, 0);
        copy_history(e, values, h, saved_, saved_values_);
    }
    history_saved_ = true;
    forces_valid_ = false;
}

void World::drop_ghosts() {
    if (ghosts_ == 0) return;
    std::vector<char> flag(particles.size(), 0);
    for (std::size_t i = 0; i < flag.size(); ++i) flag[i] = is_ghost(i);
    remove_particles(flag);
    ghosts_ = 0;
    ghost_begin_ = 0;
}

void World::forget_foreign_history() {
    const auto& id = particles.cold.id;
    KeyIndex owned(particles.size());
    for (std::size_t i = 0; i < particles.size(); ++i)
        if (!is_ghost(i)) owned.insert(id[i], 0);
    const std::size_t h = pair_history_size();
    std::vector<SavedHistory> kept;
    std::vector<double> values;
    for (const SavedHistory& e : saved_)
        if (owned.find(e.low_id()) != KeyIndex::not_found ||
            owned.find(e.high_id()) != KeyIndex::not_found)
            copy_history(e, saved_values_, h, kept, values);
    saved_.swap(kept);
    saved_values_.swap(values);
}

std::size_t World::particle_contacts() const {
    if (ghosts_ == 0) return pp_contacts_;
    // A pair of two owned particles counts here; a pair of an owned particle
    // and a ghost counts on the rank that owns the lower id; a pair of two
    // ghosts counts where one of them is owned.
    const auto& id = particles.cold.id;
    // The flags are by place in active_; the listed crossing pairs keep theirs
    // by place in crossing_pairs_ (crossing_touch_).
    std::vector<std::uint8_t> touching = pair_touching_;
    for (std::size_t s = 0; s < crossing_pairs_.size(); ++s)
        touching[crossing_place_[s]] = crossing_touch_[s];
    std::size_t count = 0;
    for (std::size_t k = 0; k < active_.size() && k < touching.size(); ++k) {
        if (!touching[k]) continue;
        const std::uint32_t a = checked_i()[k], b = checked_j()[k];
        const bool ga = is_ghost(a), gb = is_ghost(b);
        if (!ga && !gb)
            ++count;
        else if (ga != gb)
            count += ga ? id[b] < id[a] : id[a] < id[b];
    }
    return count;
}

void World::begin_view(Particles& all, std::size_t contacts, std::size_t wall_contacts) {
    view_saved_ = {decomposition, ghost_begin_, ghosts_, pp_contacts_, wall_touches_};
    decomposition = nullptr;
    ghost_begin_ = 0;
    ghosts_ = 0;
    pp_contacts_ = contacts;
    wall_touches_ = wall_contacts;
    std::swap(particles, all);
}

void World::end_view(Particles& all) {
    std::swap(particles, all);
    decomposition = view_saved_.decomposition;
    ghost_begin_ = view_saved_.ghost_begin;
    ghosts_ = view_saved_.ghosts;
    pp_contacts_ = view_saved_.contacts;
    wall_touches_ = view_saved_.wall_contacts;
}

}  // namespace sinterdem
