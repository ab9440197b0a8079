// libFuzzer target: the particle-file reader and its overlap check. Any bytes
// must either give particles or raise InputError naming the file; anything else
// (another exception, a crash, a sanitizer report, a hang) is a bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "case/particle_file.hpp"
#include "core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = "/tmp/sinterdem_fuzz_" + std::to_string(getpid()) + ".csv";
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    try {
        const auto particles = sinterdem::read_particle_file(path, 1e-3, {"feed", "steel"});
        sinterdem::check_particle_overlaps(particles, 0.05, path);
    } catch (const sinterdem::InputError&) {
    }
    return 0;
}
