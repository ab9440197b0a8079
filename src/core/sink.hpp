#pragma once
// A sink removes the particles that enter its region and counts the mass that
// left: a box, the half-space beyond a plane (the bed carried out of the domain
// by the pallet), or everything outside a box (the domain's bounds). Checked at
// an interval, as an insert_delete stage of the World.
#include <cstdint>
#include <string>

#include "core/vec3.hpp"

namespace sinterdem {

class World;

struct SinkSpec {
    enum Shape { box, beyond_plane, outside_box };
    std::string name = "sink";
    Shape shape = box;
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // box, outside_box
    Vec3 point = Vec3::Zero(),
         normal = Vec3::UnitX();  // beyond_plane: removes (x - point).normal > 0
    double every = 0.005;         // s between checks
};

class Sink {
  public:
    explicit Sink(SinkSpec spec);  // throws InputError for a zero normal or an empty box
    void operator()(World& world);
    bool takes(const Vec3& x) const;
    double mass_out() const { return mass_out_; }
    std::uint64_t count_out() const { return count_out_; }
    // On several ranks each counts what it took; a checkpoint keeps the totals.
    void set_counts(double mass_out, std::uint64_t count_out) {
        mass_out_ = mass_out;
        count_out_ = count_out;
    }
    const SinkSpec& spec() const { return spec_; }
    std::string save_state() const;
    void load_state(const std::string& bytes);

  private:
    SinkSpec spec_;
    double mass_out_ = 0;
    std::uint64_t count_out_ = 0;
    double next_check_ = 0;
};

}  // namespace sinterdem
