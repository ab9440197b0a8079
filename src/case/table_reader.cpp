#include "case/table_reader.hpp"

#include <toml++/toml.h>

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/params.hpp"

namespace sinterdem {

TableReader::TableReader(const toml::table& table, std::string path, std::string file)
    : table_(&table), path_(std::move(path)), file_(std::move(file)) {}

bool TableReader::has(const std::string& key) const {
    return table_->contains(key);
}

const toml::node* TableReader::get(const std::string& key) const {
    read_.insert(key);
    return table_->get(key);
}

std::string TableReader::where(const std::string& key) const {
    std::ostringstream out;
    out << file_;
    const toml::node* n = key.empty() ? nullptr : table_->get(key);
    const auto& src = n ? n->source() : table_->source();
    if (src.begin.line > 0) out << ":" << src.begin.line;
    out << ": " << (key.empty() ? path_ : full(key));
    return out.str();
}

void TableReader::fail(const std::string& key, const std::string& why) const {
    std::string hint;
    if (why.starts_with("is missing"))
        // A key that is missing is often there, misspelt: name it.
        for (const auto& [k, v] : *table_) {
            const std::string other(k.str());
            if (!read_.count(other) && edit_distance(key, other) <= 2) {
                hint = "; is \"" + other + "\" (line " + std::to_string(v.source().begin.line) +
                       ") a misspelling of it?";
                break;
            }
        }
    throw InputError(where(key) + ": " + why + hint);
}

namespace {
// The text of a scalar node: strings as they are, numbers printed in full.
std::optional<std::string> scalar_text(const toml::node& n) {
    if (auto s = n.value<std::string>(); s && n.is_string()) return *s;
    if (n.is_integer()) return std::to_string(*n.value<std::int64_t>());
    if (n.is_floating_point()) {
        std::ostringstream out;
        out.precision(17);
        out << *n.value<double>();
        return out.str();
    }
    if (n.is_boolean()) return *n.value<bool>() ? "true" : "false";
    return std::nullopt;
}
}  // namespace

std::string TableReader::text(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) fail(key, "is missing");
    auto t = scalar_text(*n);
    if (!t) fail(key, "must be a number or a string");
    return *t;
}

std::optional<double> TableReader::optional_quantity(const std::string& key,
                                                     const Dimension& d) const {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    if (n->is_boolean()) fail(key, "must be a number or a quantity such as \"16 mm\"");
    auto t = scalar_text(*n);
    if (!t) fail(key, "must be a number or a quantity such as \"16 mm\"");
    try {
        return parse_quantity(*t, d, full(key));
    } catch (const InputError& e) {
        fail(key, std::string(e.what()).substr(full(key).size() + 2));
    }
}

double TableReader::quantity(const std::string& key, const Dimension& d) const {
    auto v = optional_quantity(key, d);
    if (!v) fail(key, "is missing (" + to_string(d) + ")");
    return *v;
}

double TableReader::quantity(const std::string& key, const Dimension& d, double fallback) const {
    return optional_quantity(key, d).value_or(fallback);
}

Vec3 TableReader::vector(const std::string& key, const Dimension& d) const {
    const toml::node* n = get(key);
    if (!n) fail(key, "is missing (three values in " + to_string(d) + ")");
    const toml::array* a = n->as_array();
    if (!a || a->size() != 3) {
        const std::string unit = to_string(d);
        fail(key, "must be an array of three values (x, y, z" +
                      (unit == "1" || unit.empty() ? std::string(")") : ") in " + unit) +
                      (a ? ", got " + std::to_string(a->size()) : std::string(", got one value")));
    }
    Vec3 v;
    for (std::size_t k = 0; k < 3; ++k) {
        auto t = scalar_text(*a->get(k));
        if (!t) fail(key, "element " + std::to_string(k) + " is not a number or quantity");
        try {
            v[static_cast<Eigen::Index>(k)] = parse_quantity(*t, d, full(key));
        } catch (const InputError& e) {
            fail(key, std::string(e.what()).substr(full(key).size() + 2));
        }
    }
    return v;
}

Vec3 TableReader::vector(const std::string& key, const Dimension& d, const Vec3& fallback) const {
    return has(key) ? vector(key, d) : (read_.insert(key), fallback);
}

std::vector<std::array<double, 2>> TableReader::points(const std::string& key,
                                                       const Dimension& d) const {
    const toml::node* n = get(key);
    if (!n) fail(key, "is missing (a list of points [s, t] in " + to_string(d) + ")");
    const toml::array* a = n->as_array();
    if (!a)
        fail(key,
             "must be a list of points, e.g. [[\"-30 mm\", 0], [\"30 mm\", 0], [0, \"40 mm\"]]");
    std::vector<std::array<double, 2>> out;
    for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::array* pt = a->get(k)->as_array();
        if (!pt || pt->size() != 2)
            fail(key, "point " + std::to_string(k) + " must be two values [s, t]");
        std::array<double, 2> v{};
        for (std::size_t c = 0; c < 2; ++c) {
            auto t = scalar_text(*pt->get(c));
            if (!t) fail(key, "point " + std::to_string(k) + " is not two numbers or quantities");
            try {
                v[c] = parse_quantity(*t, d, full(key));
            } catch (const InputError& e) {
                fail(key, "point " + std::to_string(k) + ": " +
                              std::string(e.what()).substr(full(key).size() + 2));
            }
        }
        out.push_back(v);
    }
    return out;
}

std::pair<Vec3, Vec3> TableReader::box() const {
    const Vec3 lo = vector("min", dim::length), hi = vector("max", dim::length);
    if (!((hi - lo).array() > 0).all()) fail("max", "must exceed min in x, y and z");
    return {lo, hi};
}

std::int64_t TableReader::integer(const std::string& key, std::int64_t fallback) const {
    const toml::node* n = get(key);
    if (!n) return fallback;
    if (!n->is_integer()) fail(key, "must be an integer");
    return *n->value<std::int64_t>();
}

bool TableReader::flag(const std::string& key, bool fallback) const {
    const toml::node* n = get(key);
    if (!n) return fallback;
    if (!n->is_boolean()) fail(key, "must be true or false");
    return *n->value<bool>();
}

std::string TableReader::word(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) fail(key, "is missing");
    if (!n->is_string()) fail(key, "must be a string");
    return *n->value<std::string>();
}

std::string TableReader::word(const std::string& key, const std::string& fallback) const {
    return has(key) ? word(key) : (read_.insert(key), fallback);
}

std::vector<std::string> TableReader::words(const std::string& key) const {
    const toml::node* n = get(key);
    std::vector<std::string> out;
    if (!n) return out;
    const auto* list = n->as_array();
    if (!list) fail(key, "must be a list of strings");
    for (const auto& item : *list) {
        if (!item.is_string()) fail(key, "must be a list of strings");
        out.push_back(*item.value<std::string>());
    }
    return out;
}

std::string TableReader::choice(const std::string& key,
                                const std::vector<std::string>& options) const {
    const std::string w = word(key, options.front());
    for (const auto& o : options)
        if (o == w) return w;
    std::string list;
    for (const auto& o : options) list += (list.empty() ? "" : ", ") + o;
    fail(key, "\"" + w + "\" is not one of: " + list);
}

std::vector<std::string> TableReader::keys() const {
    std::vector<std::string> out;
    for (const auto& [k, v] : *table_) {
        out.emplace_back(k.str());
        read_.insert(out.back());
    }
    return out;
}

std::optional<TableReader> TableReader::table(const std::string& key) const {
    const toml::node* n = get(key);
    if (!n) return std::nullopt;
    const toml::table* t = n->as_table();
    if (!t) fail(key, "must be a table");
    return TableReader(*t, full(key), file_);
}

std::vector<TableReader> TableReader::tables(const std::string& key) const {
    std::vector<TableReader> out;
    const toml::node* n = get(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(key, "must be an array of tables ([[" + full(key) + "]])");
    for (std::size_t k = 0; k < a->size(); ++k) {
        const toml::table* t = a->get(k)->as_table();
        if (!t) fail(key, "element " + std::to_string(k) + " is not a table");
        out.emplace_back(*t, full(key) + "[" + std::to_string(k) + "]", file_);
    }
    return out;
}

void TableReader::finish() const {
    std::vector<std::string> known(read_.begin(), read_.end());
    for (const auto& [k, v] : *table_) {
        const std::string key(k.str());
        if (read_.count(key)) continue;
        std::string msg = "unknown key";
        if (!known.empty()) msg += " (did you mean \"" + nearest_name(key, known) + "\"?)";
        fail(key, msg);
    }
}

}  // namespace sinterdem
