#include "case/case.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <fstream>
#include <numbers>
#include <sstream>

#include "case/table_reader.hpp"
#include "contact/registry.hpp"
#include "core/error.hpp"
#include "core/plane_wall.hpp"

namespace sinterdem {
namespace {

// Applies "a.b[0].c=value" to the parsed document.
void apply_override(toml::table& root, const std::string& assignment, const std::string& file) {
    const auto eq = assignment.find('=');
    require(eq != std::string::npos && eq > 0,
            "--set " + assignment + ": expected key=value, e.g. --set run.duration=\"0.2 s\"");
    std::string path = assignment.substr(0, eq), value = assignment.substr(eq + 1);
    // a[0] -> a.0
    std::replace(path.begin(), path.end(), '[', '.');
    path.erase(std::remove(path.begin(), path.end(), ']'), path.end());
    std::vector<std::string> parts;
    std::stringstream ss(path);
    for (std::string p; std::getline(ss, p, '.');) parts.push_back(p);
    toml::node* node = &root;
    for (std::size_t k = 0; k + 1 < parts.size(); ++k) {
        if (auto* t = node->as_table()) {
            if (!t->contains(parts[k])) t->insert(parts[k], toml::table{});
            node = t->get(parts[k]);
        } else if (auto* a = node->as_array()) {
            std::size_t idx = 0;
            try {
                idx = std::stoul(parts[k]);
            } catch (...) {
                throw InputError("--set " + assignment + ": \"" + parts[k] + "\" is not an index");
            }
            require(idx < a->size(),
                    "--set " + assignment + ": " + file + " has no element " + parts[k] + " there");
            node = a->get(idx);
        } else {
            throw InputError("--set " + assignment + ": \"" + parts[k] + "\" is not a table");
        }
    }
    auto* t = node->as_table();
    require(t != nullptr, "--set " + assignment + ": the parent of the key is not a table");
    // A value that parses as TOML (numbers, arrays, quoted strings) is taken as such;
    // anything else ("0.2 s", auto) as a string.
    try {
        toml::table parsed = toml::parse("v = " + value);
        t->insert_or_assign(parts.back(), *parsed.get("v"));
    } catch (const toml::parse_error&) {
        t->insert_or_assign(parts.back(), value);
    }
}

LawSpec read_law(const TableReader& r) {
    LawSpec law;
    law.limit_force = r.choice("limit_force", {"repulsive", "net"}) == "net"
                          ? LimitForce::net
                          : LimitForce::repulsive;
    for (const auto& name : r.keys()) {
        if (name == "limit_force") continue;
        const EffectInfo* info = nullptr;
        try {
            info = &find_effect(name);
        } catch (const InputError& e) {
            throw InputError(r.where(name) + ": " + e.what());
        }
        auto params = r.table(name);
        if (!params)
            throw InputError(r.where(name) + ": must be a table of the effect's parameters");
        EffectConfig cfg{info->name, {}};
        for (const auto& key : params->keys()) cfg.params[key] = params->text(key);
        try {
            ParamValues check(info->params, cfg.params, "effect " + name);
        } catch (const InputError& e) {
            throw InputError(r.where(name) + ": " + e.what());
        }
        law.effects.push_back(std::move(cfg));
    }
    try {
        ContactLaw check(law.effects, law.limit_force);
    } catch (const InputError& e) {
        throw InputError(r.where("") + ": " + e.what());
    }
    return law;
}

std::uint16_t material_index(const Case& c, const TableReader& r) {
    const std::string name = r.word("material", c.materials.front().name);
    for (std::size_t k = 0; k < c.materials.size(); ++k)
        if (c.materials[k].name == name) return static_cast<std::uint16_t>(k);
    throw InputError(r.where("material") + ": no material named \"" + name + "\"");
}

BoxInsertionSpec read_insertion(const Case& c, const TableReader& r, std::size_t index) {
    BoxInsertionSpec s;
    s.name = r.word("name", "insertion" + std::to_string(index));
    auto region = r.table("region");
    if (!region)
        throw InputError(r.where("region") + ": is missing ({ min = [...], max = [...] })");
    s.lo = region->vector("min", dim::length);
    s.hi = region->vector("max", dim::length);
    region->finish();
    if (!((s.hi - s.lo).array() > 0).all())
        throw InputError(region->where("max") + ": must exceed min in x, y and z");
    s.by_mass = r.choice("fractions", {"number", "mass"}) == "mass";
    for (const auto& size : r.tables("sizes")) {
        const double d = size.quantity("diameter", dim::length);
        const double f = size.quantity("fraction", dim::none, 1.0);
        if (!(d > 0)) throw InputError(size.where("diameter") + ": must be positive");
        if (!(f >= 0)) throw InputError(size.where("fraction") + ": must be >= 0");
        s.sizes.push_back({d / 2, f});
        size.finish();
    }
    if (s.sizes.empty())
        throw InputError(r.where("sizes") +
                         ": give at least one size, e.g. sizes = [{ diameter = \"8 mm\" }]");
    s.material = material_index(c, r);
    s.density = c.materials[s.material].density;
    s.velocity = r.vector("velocity", dim::velocity, Vec3::Zero());
    const std::int64_t count = r.integer("count", 0);
    if (count <= 0) throw InputError(r.where("count") + ": must be a positive number of particles");
    s.count = static_cast<std::uint64_t>(count);
    s.rate = r.quantity("rate", dim::rate, 0.0);
    if (!(s.rate >= 0)) throw InputError(r.where("rate") + ": must be >= 0 (particles per second)");
    s.start = r.quantity("start", dim::time, 0.0);
    s.every = r.quantity("every", dim::time, s.every);
    if (!(s.every >= 0)) throw InputError(r.where("every") + ": must be >= 0");
    s.seed = c.run.seed * 1000003ULL + index;
    r.finish();
    return s;
}

Case read_case(const toml::table& root, const std::string& file) {
    Case c;
    c.file = file;
    TableReader top(root, "", file);

    auto run = top.table("run");
    if (!run) throw InputError(file + ": the case needs a [run] table (duration, dt, ...)");
    c.run.duration = run->quantity("duration", dim::time);
    if (!(c.run.duration > 0)) throw InputError(run->where("duration") + ": must be positive");
    if (run->has("dt") && run->text("dt") == "auto")
        c.run.dt.reset();
    else if (run->has("dt")) {
        c.run.dt = run->quantity("dt", dim::time);
        if (!(*c.run.dt > 0)) throw InputError(run->where("dt") + ": must be positive or \"auto\"");
    } else
        run->mark("dt");
    const std::int64_t seed = run->integer("seed", 1);
    if (seed < 0) throw InputError(run->where("seed") + ": must be >= 0");
    c.run.seed = static_cast<std::uint64_t>(seed);
    const std::int64_t threads = run->integer("threads", 1);
    if (threads < 1 || threads > 1024)
        throw InputError(run->where("threads") + ": must be 1 to 1024");
    c.run.threads = static_cast<int>(threads);
    c.run.skin = run->quantity("skin", dim::length, 0.0);
    if (!(c.run.skin >= 0)) throw InputError(run->where("skin") + ": must be >= 0");
    c.run.gravity = run->vector("gravity", dim::acceleration, Vec3(0, 0, -9.81));
    run->finish();

    for (const auto& m : top.tables("materials")) {
        MaterialSpec spec{m.word("name"), m.quantity("density", dim::density)};
        if (!(spec.density > 0)) throw InputError(m.where("density") + ": must be positive");
        m.finish();
        c.materials.push_back(spec);
    }
    if (c.materials.empty()) throw InputError(file + ": the case needs at least one [[materials]]");

    auto contact = top.table("contact");
    if (!contact) throw InputError(file + ": the case needs a [contact] table (the contact law)");
    c.contact = read_law(*contact);

    std::size_t k = 0;
    for (const auto& w : top.tables("walls")) {
        PlaneSpec p;
        p.name = w.word("name", "wall" + std::to_string(k++));
        const std::string type = w.choice("type", {"plane"});
        (void)type;
        p.point = w.vector("point", dim::length);
        p.normal = w.vector("normal", dim::none);
        if (!(p.normal.norm() > 0)) throw InputError(w.where("normal") + ": must not be zero");
        p.velocity = w.vector("velocity", dim::velocity, Vec3::Zero());
        if (auto law = w.table("contact")) p.law = read_law(*law);
        w.finish();
        c.walls.push_back(p);
    }

    k = 0;
    for (const auto& ins : top.tables("insertions"))
        c.insertions.push_back(read_insertion(c, ins, k++));
    if (c.insertions.empty())
        throw InputError(file + ": the case inserts no particles ([[insertions]])");

    if (auto out = top.table("output")) {
        c.output.folder = out->word("folder", c.output.folder);
        c.output.vtk_every = out->quantity("vtk_every", dim::time, 0.0);
        c.output.stats_every = out->quantity("stats_every", dim::time, 0.0);
        if (!(c.output.vtk_every >= 0))
            throw InputError(out->where("vtk_every") + ": must be >= 0");
        if (!(c.output.stats_every >= 0))
            throw InputError(out->where("stats_every") + ": must be >= 0");
        out->finish();
    }
    top.finish();
    return c;
}

}  // namespace

Case parse_case(const std::string& text, const std::string& name,
                const std::vector<std::string>& overrides) {
    toml::table root;
    try {
        root = toml::parse(text, name);
    } catch (const toml::parse_error& err) {
        std::ostringstream msg;
        msg << name << ":" << err.source().begin.line << ":" << err.source().begin.column << ": "
            << err.description();
        throw InputError(msg.str());
    }
    for (const auto& o : overrides) apply_override(root, o, name);
    Case c = read_case(root, name);
    std::ostringstream resolved;
    resolved << root << "\n";
    c.resolved = resolved.str();
    return c;
}

Case load_case(const std::string& path, const std::vector<std::string>& overrides) {
    std::ifstream in(path);
    if (!in) throw InputError(path + ": cannot open the case file");
    std::stringstream text;
    text << in.rdbuf();
    return parse_case(text.str(), path, overrides);
}

std::unique_ptr<Simulation> build_simulation(const Case& c) {
    auto sim = std::make_unique<Simulation>();
    World& w = sim->world;
    w.gravity = c.run.gravity;
    w.threads = c.run.threads;
    w.set_particle_model(
        std::make_shared<const ContactLaw>(c.contact.effects, c.contact.limit_force));
    for (const auto& p : c.walls) {
        std::shared_ptr<const ContactModel> law;
        if (p.law) law = std::make_shared<const ContactLaw>(p.law->effects, p.law->limit_force);
        w.add_wall(std::make_unique<PlaneWall>(p.name, p.point, p.normal, p.velocity), law);
    }
    double r_min = 1e300;
    sim->smallest_mass = 1e300;
    for (const auto& spec : c.insertions) {
        auto ins = std::make_shared<BoxInsertion>(spec);
        sim->smallest_mass = std::min(sim->smallest_mass, ins->smallest_mass());
        for (const auto& s : spec.sizes) r_min = std::min(r_min, s.radius);
        sim->insertions.push_back(ins);
        w.insert_delete_stage.push_back([ins](World& world) { (*ins)(world); });
    }
    // Default skin: 20% of the smallest radius, a common compromise between
    // the cost of the pair list and how often it is rebuilt.
    w.skin = c.run.skin > 0 ? c.run.skin : 0.2 * r_min;
    w.dt = c.run.dt ? *c.run.dt
                    : w.contact_time(sim->smallest_mass).seconds / World::auto_steps_per_contact;
    w.check_time_step(sim->smallest_mass);
    return sim;
}

}  // namespace sinterdem
