#include "io/input_file.hpp"

#include <filesystem>

#include "core/error.hpp"

namespace sinterdem {

void check_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status s = fs::status(path, ec);  // through symbolic links
    if (ec || !fs::exists(s)) throw InputError(path + ": cannot open " + what + " (not found)");
    if (fs::is_directory(s)) throw InputError(path + ": " + what + " is a folder, not a file");
    if (!fs::is_regular_file(s))
        throw InputError(path + ": " + what +
                         " is not a regular file (a device or a pipe cannot be read as one)");
    const std::uintmax_t size = fs::file_size(path, ec);
    if (!ec && size > max_bytes)
        throw InputError(path + ": " + what + " is " + std::to_string(size >> 20) +
                         " MiB, more than the " + std::to_string(max_bytes >> 20) +
                         " MiB such a file may have");
}

}  // namespace sinterdem
