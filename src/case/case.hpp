#pragma once
// A case: the TOML file read into checked, typed values (SI), and the world
// built from it. See README.md, "Case files", for every key.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contact/contact_law.hpp"
#include "core/insertion.hpp"
#include "core/sink.hpp"
#include "core/world.hpp"
#include "mesh/candidate_search.hpp"
#include "mesh/mesh_loader.hpp"
#include "mesh/rigid_motion.hpp"

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml

namespace sinterdem {

struct LawSpec {
    std::vector<EffectConfig> effects;
    LimitForce limit_force = LimitForce::repulsive;
};

struct MaterialSpec {
    std::string name;
    double density;  // kg/m^3
};

struct WallSpec {
    std::string name;
    bool enabled = true;  // enabled = false leaves the wall out (e.g. the case without a bar)
    std::string type;     // "plane", "mesh" (a file), or a generated "box" or "parallelogram"
    // plane
    Vec3 point = Vec3::Zero(), normal = Vec3::UnitZ(), velocity = Vec3::Zero();
    // mesh: the file (relative to the case file's folder), its units and transform
    std::string file;
    MeshTransform transform;
    std::optional<TriangleMesh> shape;  // a generated wall's mesh
    RigidMotionSpec motion;
    std::optional<BedEvent> start_event;  // motion.start_when = "bed_height >= <length>"
    SearchBackend search = SearchBackend::embree;
    double merge_angle_deg = 20;
    std::optional<LawSpec> law;  // none: the particles' law
};

struct RunSpec {
    double duration = 0;       // s
    std::optional<double> dt;  // s; none: "auto"
    std::string dt_origin;     // "case.toml:3: run.dt", for messages
    std::uint64_t seed = 1;
    int threads = 1;
    double skin = 0;               // m; 0: a fifth of the smallest particle radius... set on load
    double skin_lookahead = 0;     // s; margins by speed (World::skin_lookahead), 0: off
    double skin_max = 0;           // m; 0: 4 skin
    double prune_fraction = 0.25;  // of each margin: the pruned pair list (World::prune_fraction)
    std::uint64_t rebuild_every_max = 2000;  // steps (World::rebuild_every_max), 0: off
    Vec3 gravity = Vec3(0, 0, -9.81);
    double max_overlap = 0.5;  // blow-up guard: fraction of the smaller radius
    double max_speed = 100;    // blow-up guard, m/s
};

// Particles read from a file at the start (see case/particle_file.hpp).
struct InitialSpec {
    std::string file;           // absolute
    double scale = 1;           // the file's length unit, m
    double max_overlap = 0.05;  // of the smaller radius, between spheres or with a wall
    std::string origin;         // "case.toml:40: initial.file", for messages
};

struct OutputSpec {
    std::string folder = "out";
    double vtk_every = 0;         // s; 0: only the final state
    double stats_every = 0;       // s; 0: every 1% of the duration
    double checkpoint_every = 0;  // s; 0: every 10% of the duration
};

struct Case {
    std::string file;
    RunSpec run;
    std::vector<MaterialSpec> materials;
    LawSpec contact;
    std::vector<WallSpec> walls;
    std::vector<InsertionSpec> insertions;
    std::optional<InitialSpec> initial;
    std::vector<SinkSpec> sinks;  // the [domain], when given, is the first: everything outside it
    OutputSpec output;
    std::string resolved;  // the case as TOML after the overrides
    std::string
        identity;  // the resolved case without run.duration and [output] (checkpoints match it)
    // The parsed document after the overrides, for tables read by upper floors
    // ([[probes]] by analysis/).
    std::shared_ptr<const toml::table> document;
};

// Reads a case file; `overrides` are "key.path=value" (--set). Throws InputError
// with the file, line and key.
Case load_case(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from TOML text (for tests); `name` stands for the file in messages.
Case parse_case(const std::string& text, const std::string& name,
                const std::vector<std::string>& overrides = {});

struct Simulation {
    World world;
    std::vector<std::string> mesh_reports;  // one line per mesh: triangles, welds, warnings
    std::vector<std::shared_ptr<Insertion>> insertions;
    std::vector<std::shared_ptr<Sink>> sinks;
    double smallest_mass = 0;  // kg, of any particle the case inserts
};

// The case's material names, in order (material indices refer to them).
std::vector<std::string> material_names(const Case& c);

// Builds the world; resolves dt = "auto" and checks the time step.
std::unique_ptr<Simulation> build_simulation(const Case& c);

}  // namespace sinterdem
