#include "io/atomic_file.hpp"

#include "core/error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <unistd.h>

namespace sinterdem {

void write_file_atomically(const std::string& path, std::string_view bytes) {
    const std::string tmp = path + ".tmp";
    auto fail = [&](const char* what) {
        const std::string reason = std::strerror(errno);
        std::remove(tmp.c_str());
        throw IoError(path + ": cannot " + what + " (" + reason + ")");
    };
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) fail("create the file");
    const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    const bool flushed = std::fflush(f) == 0 && fsync(fileno(f)) == 0;
    if (std::fclose(f) != 0 || !written || !flushed) fail("write the file");
    if (std::rename(tmp.c_str(), path.c_str()) != 0) fail("rename the new file into place");
}

}  // namespace sinterdem
