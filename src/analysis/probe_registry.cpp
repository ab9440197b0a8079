#include "analysis/probe.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>

#include "case/case.hpp"
#include "case/table_reader.hpp"
#include "core/error.hpp"
#include "core/params.hpp"

namespace sinterdem {

const std::vector<ProbeInfo>& probe_registry() {
    static const std::vector<ProbeInfo> registry = {
        region_mass_info(),      flow_through_plane_info(),
        bed_height_probe_info(), angle_of_repose_probe_info(),
        porosity_probe_info(),   centroid_info(),
        wall_force_info(),
    };
    return registry;
}

std::unique_ptr<Probe> make_probe(const std::string& type, const TableReader& table) {
    std::vector<std::string> known;
    for (const auto& p : probe_registry()) {
        if (p.type == type) return p.make(table);
        known.push_back(p.type);
    }
    throw InputError(table.where("type") + ": unknown probe type \"" + type +
                     "\" (did you mean \"" + nearest_name(type, known) + "\"?)");
}

namespace {

// The case's document with the walls left out (enabled = false) dropped from
// the lists of walls the probes name (a porosity probe's solids, a
// wall_force probe's walls): a wall switched off is not there to measure.
toml::table without_disabled_walls(const Case& c) {
    toml::table doc = *c.document;
    auto* probes = doc["probes"].as_array();
    if (!probes) return doc;
    auto disabled = [&](const toml::node& n) {
        const auto name = n.value<std::string>();
        return name && std::any_of(c.walls.begin(), c.walls.end(), [&](const WallSpec& w) {
                   return !w.enabled && w.name == *name;
               });
    };
    for (auto& p : *probes)
        if (auto* t = p.as_table())
            for (const char* key : {"solids", "walls"})
                if (auto* names = t->get_as<toml::array>(key))
                    for (std::size_t k = names->size(); k-- > 0;)
                        if (disabled(*names->get(k)))
                            names->erase(names->cbegin() + static_cast<std::ptrdiff_t>(k));
    return doc;
}

}  // namespace

std::vector<NamedProbe> make_probes(const Case& c) {
    std::vector<NamedProbe> out;
    if (!c.document) return out;
    const toml::table doc = without_disabled_walls(c);
    TableReader top(doc, "", c.file);
    std::size_t k = 0;
    for (const auto& t : top.tables("probes")) {
        NamedProbe p;
        p.name = t.word("name", "probe" + std::to_string(k++));
        for (char ch : p.name)
            if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
                throw InputError(t.where("name") +
                                 ": use letters, digits, _ and - only (it names a file)");
        for (const auto& other : out)
            if (other.name == p.name)
                throw InputError(t.where("name") + ": a second probe named \"" + p.name +
                                 "\" (both would write probe_" + p.name + ".csv)");
        p.every = t.quantity("every", dim::time, 0.0);
        if (!(p.every >= 0)) throw InputError(t.where("every") + ": must be >= 0");
        p.probe = make_probe(t.word("type"), t);
        t.finish();
        out.push_back(std::move(p));
    }
    return out;
}

}  // namespace sinterdem
