#pragma once
// What the study files (bar studies, model studies) share: parsing with errors
// that name the file and line, and paths relative to the study file.
#include <toml++/toml.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.hpp"

namespace sinterdem {

inline toml::table parse_study_file(const std::string& path) {
    try {
        return toml::parse_file(path);
    } catch (const toml::parse_error& err) {
        throw InputError(path + ":" + std::to_string(err.source().begin.line) + ": " +
                         std::string(err.description()));
    }
}

// The whole file ("" when it cannot be read: callers compare it with what they expect).
inline std::string read_text(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

// `relative` taken from the folder of `file`, absolute and normalised.
inline std::string path_beside(const std::string& file, const std::string& relative) {
    const std::filesystem::path p(relative);
    return std::filesystem::absolute(
               p.is_absolute() ? p : std::filesystem::path(file).parent_path() / p)
        .lexically_normal()
        .string();
}

}  // namespace sinterdem
