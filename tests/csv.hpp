#pragma once
// Small readers for the CSV files that runs write, for the case tests.
#include <sstream>
#include <string>
#include <vector>

namespace sinterdem::testing {

inline std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream s(line);
    for (std::string f; std::getline(s, f, ',');) out.push_back(f);
    return out;
}

inline std::string last_line(const std::string& text) {
    const auto end = text.find_last_not_of('\n');
    const auto start = text.rfind('\n', end);
    return text.substr(start == std::string::npos ? 0 : start + 1,
                       end - (start == std::string::npos ? 0 : start + 1) + 1);
}

// The lines of a CSV text after its header, split into fields.
inline std::vector<std::vector<std::string>> rows(const std::string& text) {
    std::vector<std::vector<std::string>> out;
    std::stringstream s(text);
    std::string line;
    std::getline(s, line);
    while (std::getline(s, line))
        if (!line.empty()) out.push_back(split(line));
    return out;
}

}  // namespace sinterdem::testing
