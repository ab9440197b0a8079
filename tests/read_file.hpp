#pragma once
// The whole content of a file, for tests that compare outputs (empty if missing).
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace sinterdem::testing {

inline std::string read_file(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

}  // namespace sinterdem::testing
