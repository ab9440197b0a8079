#pragma once
// Insertion of spheres into a box region, all at once or at a rate, with a
// discrete size distribution (by number or by mass fraction). New spheres never
// overlap existing ones or each other: a position is drawn at random and kept only
// if it is free; when the region is full the rest wait for the next step.
// Used as an insert_delete stage of the World.
#include <cstdint>
#include <string>
#include <vector>

#include "core/random.hpp"
#include "core/vec3.hpp"

namespace sinterdem {

class World;

struct SizeClass {
    double radius;    // m
    double fraction;  // share of the class (normalised over the classes)
};

struct BoxInsertionSpec {
    std::string name = "insertion";
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the region, m (spheres lie wholly inside)
    std::vector<SizeClass> sizes;
    bool by_mass = false;   // fractions are mass fractions, else number fractions
    double density = 2500;  // kg/m^3
    Vec3 velocity = Vec3::Zero();
    std::uint64_t count = 0;  // total number of spheres
    double rate = 0;          // spheres per second; 0: all at the start time
    double start = 0;         // s
    double every = 0.005;     // s between insertion events: each event inserts what is due,
                              // so the neighbour lists are not rebuilt at every step
    std::uint64_t seed = 1;
    std::uint16_t material = 0;
};

class BoxInsertion {
  public:
    explicit BoxInsertion(BoxInsertionSpec spec);  // throws InputError for bad values
    void operator()(World& world);
    std::uint64_t inserted() const { return inserted_; }
    double smallest_mass() const;
    const BoxInsertionSpec& spec() const { return spec_; }
    std::string save_state() const;
    void load_state(const std::string& bytes);

  private:
    double draw_radius();

    BoxInsertionSpec spec_;
    std::vector<double> cumulative_;  // number-fraction CDF over size classes
    Random random_;
    std::uint64_t inserted_ = 0;
    double next_event_ = -1;  // s; < 0: at the start time
};

}  // namespace sinterdem
