#pragma once
// Parameters of a plug-in (an effect, a probe): what it declares (ParamSpec), what the user gave
// (ParamInput), and the checked values the effect is made from (ParamValues).
// Reading is checked against the declaration, so a misspelt key, a wrong unit
// or a value out of range is an error that names the effect and the key.
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <variant>
#include <vector>

#include "core/units.hpp"

namespace sinterdem {

struct ParamSpec {
    std::string name;
    Dimension dimension;
    std::optional<double> default_value;  // none: required unless `optional` is set
    std::string doc;
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool min_open = false;  // value must be > min rather than >= min
    bool optional = false;  // may be left out with no default (e.g. one of two alternatives)
    std::vector<std::string> choices;  // non-empty: a word out of these, the first is the default

    static ParamSpec number(std::string name, Dimension d, std::optional<double> def,
                            std::string doc) {
        ParamSpec s;
        s.name = std::move(name);
        s.dimension = d;
        s.default_value = def;
        s.doc = std::move(doc);
        return s;
    }
    static ParamSpec choice(std::string name, std::vector<std::string> options, std::string doc) {
        ParamSpec s;
        s.name = std::move(name);
        s.choices = std::move(options);
        s.doc = std::move(doc);
        return s;
    }
    ParamSpec& at_least(double lo, bool open = false) {
        min = lo;
        min_open = open;
        return *this;
    }
    ParamSpec& at_most(double hi) {
        max = hi;
        return *this;
    }
    ParamSpec& may_be_absent() {
        optional = true;
        return *this;
    }
    // "N/m, > 0, default 2000" for listings.
    std::string describe() const;
};

// A value as the user wrote it: a number (SI), a quantity with units, or a word.
using ParamInput = std::map<std::string, std::string>;

class ParamValues {
  public:
    // Checks `input` against `specs`; `owner` names the effect in errors
    // ("effect tangential_spring"). Throws InputError.
    ParamValues(const std::vector<ParamSpec>& specs, const ParamInput& input,
                const std::string& owner);
    bool has(const std::string& name) const { return numbers_.count(name) > 0; }
    // Whether the user gave it (not its default).
    bool given(const std::string& name) const { return given_.count(name) > 0; }
    double number(const std::string& name) const;
    const std::string& word(const std::string& name) const;

  private:
    std::map<std::string, double> numbers_;
    std::map<std::string, std::string> words_;
    std::set<std::string> given_;
};

// The known name closest to `name` (edit distance), for "did you mean" hints.
std::string nearest_name(const std::string& name, const std::vector<std::string>& known);
// Levenshtein distance: insertions, deletions and substitutions of characters.
std::size_t edit_distance(const std::string& a, const std::string& b);

}  // namespace sinterdem
