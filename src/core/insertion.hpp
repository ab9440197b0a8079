#pragma once
// Insertion of spheres into a region (a box or an upright cylinder), all at once
// or at a rate, by count or by mass, with a size distribution: discrete sizes or
// sieve classes (diameters uniform within a class), weighted by number or by mass.
// New spheres never overlap existing ones or each other: a position is drawn at
// random and kept only if free; when the region is full, the rest wait for the
// next insertion event. Each sphere records its birth time (its colour follows
// from it). Used as an insert_delete stage of the World.
#include <cstdint>
#include <string>
#include <vector>

#include <optional>
#include <utility>

#include "core/bed_height.hpp"
#include "core/random.hpp"
#include "core/vec3.hpp"

namespace sinterdem {

class World;

struct SizeClass {
    double radius_min;  // m
    double radius_max;  // m; equal to radius_min for a discrete size
    double fraction;    // share of the class (normalised over the classes)
};

struct InsertionRegion {
    enum Shape { box, cylinder };
    Shape shape = box;
    Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // box; for a cylinder its bounding box
    Vec3 base = Vec3::Zero();                   // cylinder: centre of the bottom face, axis +z
    double radius = 0, height = 0;              // cylinder, m
    static InsertionRegion make_box(const Vec3& lo, const Vec3& hi);
    static InsertionRegion make_cylinder(const Vec3& base, double radius, double height);
    bool holds(const Vec3& x, double r) const;  // the whole sphere lies inside
    double volume() const;
};

struct InsertionSpec {
    std::string name = "insertion";
    std::string
        origin;  // where the region was given ("case.toml:30: insertions[0].region"), for messages
    InsertionRegion region;
    std::vector<SizeClass> sizes;
    bool by_mass = false;   // fractions are mass fractions, else number fractions
    double density = 2500;  // kg/m^3
    Vec3 velocity = Vec3::Zero();
    std::uint64_t count = 0;  // total number of spheres (when mass is 0)
    double mass = 0;          // total mass, kg (when count is 0)
    double rate = 0;          // spheres per second (count) or kg per second (mass); 0: all at once
    double start = 0;         // s
    // Events: the feed starts (counting its rate from then) once the bed reaches
    // a height, and stops for good once it reaches another.
    std::optional<BedEvent> start_event, stop_event;
    double every = 0.005;  // s between insertion events: each event inserts what is due,
                           // so the neighbour lists are not rebuilt at every step
    std::uint64_t seed = 1;
    std::uint16_t material = 0;
    // A feed that falls behind its rate stops the run (SimulationError) rather
    // than warning and going on with less.
    bool strict = false;
};

class Insertion {
  public:
    explicit Insertion(InsertionSpec spec);  // throws InputError for bad values
    void operator()(World& world);
    std::uint64_t inserted() const { return inserted_; }
    double inserted_mass() const { return inserted_mass_; }
    bool finished() const;  // all inserted, or stopped by its event
    double smallest_mass() const;
    const InsertionSpec& spec() const { return spec_; }
    std::string save_state() const;
    void load_state(const std::string& bytes);

    // What was delivered against what was asked. A feed with a rate falls
    // behind when, after an event that found its region full, more than one
    // event's share of what was due is still missing: the first time, a
    // warning is left for take_warning() (or, with spec.strict, the event
    // throws SimulationError). All at once, a region too small for the whole
    // spreads the insertion over the events until it is in.
    bool fell_behind() const { return behind_since_ >= 0; }
    std::string take_warning() { return std::exchange(warning_, {}); }
    // One line for the run summary: spheres and mass delivered, from when to
    // when, the mean rate against the rate asked, how far behind at worst.
    std::string report() const;

  private:
    double draw_radius();
    double sphere_mass(double r) const;

    InsertionSpec spec_;
    std::vector<double> cumulative_;  // number-fraction CDF over size classes
    Random random_;
    std::uint64_t inserted_ = 0;
    double inserted_mass_ = 0;
    double next_event_ = -1;  // s; < 0: at the start time
    double start_ = 0;        // s: spec.start, or when the start event came
    bool on_hold_ = false;    // waiting for the start event
    bool stopped_ = false;    // the stop event came
    // Delivery against what was asked (see report()), in the feed's unit
    // (spheres or kg).
    double first_time_ = -1, last_time_ = -1;  // s: the first and the last sphere placed
    double behind_since_ = -1;                 // s; < 0: never behind
    double worst_behind_ = 0, worst_due_ = 0;  // the largest shortfall, and what was due then
    std::uint64_t events_ = 0, full_events_ = 0;
    std::string warning_;
    double delivered() const;  // spheres or kg
    void note_delivery(double due, bool full, double now);
};

}  // namespace sinterdem
