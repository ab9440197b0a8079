#include "core/insertion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include "core/error.hpp"
#include "core/serial.hpp"
#include "core/world.hpp"

namespace sinterdem {

BoxInsertion::BoxInsertion(BoxInsertionSpec spec) : spec_(std::move(spec)), random_(spec_.seed) {
    const std::string& n = spec_.name;
    require(!spec_.sizes.empty(), "insertion " + n + ": no sizes given");
    require(spec_.density > 0 && std::isfinite(spec_.density),
            "insertion " + n + ": density must be positive, got " + std::to_string(spec_.density));
    require(spec_.every >= 0 && std::isfinite(spec_.every),
            "insertion " + n + ": every must be >= 0, got " + std::to_string(spec_.every));
    require(spec_.rate >= 0 && std::isfinite(spec_.rate),
            "insertion " + n + ": rate must be >= 0, got " + std::to_string(spec_.rate));
    require(spec_.lo.allFinite() && spec_.hi.allFinite() && spec_.velocity.allFinite(),
            "insertion " + n + ": region and velocity must be finite");
    double total = 0;
    for (const auto& s : spec_.sizes) {
        require(s.radius > 0 && std::isfinite(s.radius),
                "insertion " + n + ": particle radius must be positive, got " +
                    std::to_string(s.radius));
        require(
            s.fraction >= 0 && std::isfinite(s.fraction),
            "insertion " + n + ": size fraction must be >= 0, got " + std::to_string(s.fraction));
        const double diameter = 2 * s.radius;
        require(((spec_.hi - spec_.lo).array() > diameter).all(),
                "insertion " + n + ": the region is smaller than a particle of diameter " +
                    std::to_string(diameter) + " m");
        // Mass fractions become number fractions: n_k ~ f_k / r_k^3.
        total += spec_.by_mass ? s.fraction / std::pow(s.radius, 3) : s.fraction;
        cumulative_.push_back(total);
    }
    require(total > 0, "insertion " + n + ": the size fractions add up to zero");
    for (double& c : cumulative_) c /= total;
}

double BoxInsertion::draw_radius() {
    const double u = random_.uniform();
    for (std::size_t k = 0; k < cumulative_.size(); ++k)
        if (u < cumulative_[k]) return spec_.sizes[k].radius;
    return spec_.sizes.back().radius;
}

std::string BoxInsertion::save_state() const {
    ByteWriter w;
    w.pod(inserted_);
    w.pod(random_.state());
    w.pod(next_event_);
    return w.bytes();
}

void BoxInsertion::load_state(const std::string& bytes) {
    ByteReader r(bytes, "checkpoint: insertion " + spec_.name);
    inserted_ = r.pod<std::uint64_t>();
    random_.set_state(r.pod<std::uint64_t>());
    next_event_ = r.pod<double>();
    if (!r.done()) r.fail("unexpected bytes");
}

double BoxInsertion::smallest_mass() const {
    double r = spec_.sizes[0].radius;
    for (const auto& s : spec_.sizes) r = std::min(r, s.radius);
    return spec_.density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
}

void BoxInsertion::operator()(World& world) {
    if (world.time < spec_.start || inserted_ >= spec_.count) return;
    if (next_event_ >= 0 && world.time < next_event_) return;
    next_event_ = std::max(world.time, spec_.start) + spec_.every;
    std::uint64_t target = spec_.count;
    if (spec_.rate > 0)
        target = std::min<std::uint64_t>(
            spec_.count, static_cast<std::uint64_t>((world.time - spec_.start) * spec_.rate) + 1);
    if (target <= inserted_) return;

    // A hash grid of the spheres that could touch the region, and of the new ones.
    double r_max = 0;
    for (const auto& s : spec_.sizes) r_max = std::max(r_max, s.radius);
    auto& p = world.particles;
    for (double r : p.radius) r_max = std::max(r_max, r);
    const double cell = 2 * r_max;
    auto key = [&](const Vec3& x) {
        const auto c = ((x - spec_.lo) / cell).array().floor().cast<std::int64_t>();
        return (c[0] & 0x1fffff) | (c[1] & 0x1fffff) << 21 | (c[2] & 0x1fffff) << 42;
    };
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
    const Vec3 margin = Vec3::Constant(2 * r_max);
    for (std::size_t i = 0; i < p.size(); ++i)
        if (((p.x[i] - spec_.lo + margin).array() >= 0).all() &&
            ((spec_.hi + margin - p.x[i]).array() >= 0).all())
            grid[key(p.x[i])].push_back(static_cast<std::uint32_t>(i));
    auto is_free = [&](const Vec3& x, double r) {
        const auto c = ((x - spec_.lo) / cell).array().floor().cast<std::int64_t>();
        for (std::int64_t dz = -1; dz <= 1; ++dz)
            for (std::int64_t dy = -1; dy <= 1; ++dy)
                for (std::int64_t dx = -1; dx <= 1; ++dx) {
                    const std::int64_t k = ((c[0] + dx) & 0x1fffff) |
                                           ((c[1] + dy) & 0x1fffff) << 21 |
                                           ((c[2] + dz) & 0x1fffff) << 42;
                    auto it = grid.find(k);
                    if (it == grid.end()) continue;
                    for (auto j : it->second) {
                        const double reach = r + p.radius[j];
                        if ((p.x[j] - x).squaredNorm() < reach * reach) return false;
                    }
                }
        return true;
    };

    constexpr int tries_per_sphere = 50;
    while (inserted_ < target) {
        const double r = draw_radius();
        bool placed = false;
        for (int t = 0; t < tries_per_sphere && !placed; ++t) {
            const Vec3 x(random_.uniform(spec_.lo.x() + r, spec_.hi.x() - r),
                         random_.uniform(spec_.lo.y() + r, spec_.hi.y() - r),
                         random_.uniform(spec_.lo.z() + r, spec_.hi.z() - r));
            if (!is_free(x, r)) continue;
            p.add(x, spec_.velocity, r, spec_.density, world.time, spec_.material);
            grid[key(x)].push_back(static_cast<std::uint32_t>(p.size() - 1));
            placed = true;
        }
        if (!placed) break;  // the region is full for now
        ++inserted_;
    }
}

}  // namespace sinterdem
