#include "core/sink.hpp"

#include <vector>

#include "core/error.hpp"
#include "core/serial.hpp"
#include "core/world.hpp"

namespace sinterdem {

Sink::Sink(SinkSpec spec) : spec_(std::move(spec)) {
    require(spec_.lo.allFinite() && spec_.hi.allFinite() && spec_.point.allFinite() &&
                spec_.normal.allFinite(),
            "sink " + spec_.name + ": coordinates must be finite");
    if (spec_.shape == SinkSpec::beyond_plane) {
        require(spec_.normal.norm() > 0, "sink " + spec_.name + ": the normal must not be zero");
        spec_.normal.normalize();
    } else {
        require(((spec_.hi - spec_.lo).array() > 0).all(),
                "sink " + spec_.name + ": max must exceed min in x, y and z");
    }
}

bool Sink::takes(const Vec3& x) const {
    const bool inside = inside_box(x, spec_.lo, spec_.hi);
    switch (spec_.shape) {
        case SinkSpec::box:
            return inside;
        case SinkSpec::outside_box:
            return !inside;
        case SinkSpec::beyond_plane:
            return (x - spec_.point).dot(spec_.normal) > 0;
    }
    return false;
}

void Sink::operator()(World& world) {
    if (world.time < next_check_) return;
    next_check_ = world.time + spec_.every;
    const auto& p = world.particles;
    std::vector<char> flag(p.size(), 0);
    bool any = false;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (!world.is_ghost(i) && takes(p.x[i])) {  // a ghost is its owner's to take
            flag[i] = 1;
            any = true;
            mass_out_ += p.mass(i);
            ++count_out_;
        }
    if (any) world.remove_particles(flag);
}

std::string Sink::save_state() const {
    ByteWriter w;
    w.pod(mass_out_);
    w.pod(count_out_);
    w.pod(next_check_);
    return w.bytes();
}

void Sink::load_state(const std::string& bytes) {
    ByteReader r(bytes, "checkpoint: sink " + spec_.name);
    mass_out_ = r.pod<double>();
    count_out_ = r.pod<std::uint64_t>();
    next_check_ = r.pod<double>();
    if (!r.done()) r.fail("unexpected bytes");
}

}  // namespace sinterdem
