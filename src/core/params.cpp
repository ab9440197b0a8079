#include "core/params.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace sinterdem {

std::size_t edit_distance(const std::string& a, const std::string& b) {
    std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
    for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
    for (std::size_t i = 1; i <= a.size(); ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= b.size(); ++j)
            cur[j] = std::min(
                {prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0u : 1u)});
        std::swap(prev, cur);
    }
    return prev[b.size()];
}

std::string nearest_name(const std::string& name, const std::vector<std::string>& known) {
    std::string best;
    std::size_t best_d = std::numeric_limits<std::size_t>::max();
    for (const auto& k : known)
        if (const auto d = edit_distance(name, k); d < best_d) {
            best_d = d;
            best = k;
        }
    return best;
}

std::string ParamSpec::describe() const {
    std::ostringstream out;
    if (!choices.empty()) {
        for (std::size_t k = 0; k < choices.size(); ++k) out << (k ? " | " : "") << choices[k];
        out << ", default " << choices[0];
        return out.str();
    }
    out << (dimension == dim::none ? "-" : to_string(dimension));
    if (std::isfinite(min)) out << ", " << (min_open ? "> " : ">= ") << min;
    if (std::isfinite(max)) out << ", <= " << max;
    if (default_value)
        out << ", default " << *default_value;
    else if (optional)
        out << ", optional";
    else
        out << ", required";
    return out.str();
}

ParamValues::ParamValues(const std::vector<ParamSpec>& specs, const ParamInput& input,
                         const std::string& owner) {
    std::vector<std::string> known;
    for (const auto& s : specs) known.push_back(s.name);
    for (const auto& [key, text] : input)
        if (std::find(known.begin(), known.end(), key) == known.end())
            throw InputError(owner + ": unknown parameter \"" + key + "\" (did you mean \"" +
                             nearest_name(key, known) + "\"?)");
    for (const auto& s : specs) {
        auto it = input.find(s.name);
        if (it != input.end()) given_.insert(s.name);
        const std::string what = owner + "." + s.name;
        if (!s.choices.empty()) {
            const std::string w = it == input.end() ? s.choices[0] : it->second;
            if (std::find(s.choices.begin(), s.choices.end(), w) == s.choices.end())
                throw InputError(what + " = \"" + w + "\" is not one of: " + s.describe());
            words_[s.name] = w;
            continue;
        }
        if (it == input.end()) {
            if (s.default_value)
                numbers_[s.name] = *s.default_value;
            else if (!s.optional)
                throw InputError(what + " is required (" + s.doc + ", " + to_string(s.dimension) +
                                 ")");
            continue;
        }
        const double v = parse_quantity(it->second, s.dimension, what);
        const bool below = s.min_open ? !(v > s.min) : !(v >= s.min);
        if (below || v > s.max)
            throw InputError(what + " = " + it->second + " is out of range (" + s.describe() + ")");
        numbers_[s.name] = v;
    }
}

double ParamValues::number(const std::string& name) const {
    auto it = numbers_.find(name);
    require(it != numbers_.end(), "internal: parameter " + name + " was not read");
    return it->second;
}

const std::string& ParamValues::word(const std::string& name) const {
    auto it = words_.find(name);
    require(it != words_.end(), "internal: parameter " + name + " was not read");
    return it->second;
}

}  // namespace sinterdem
