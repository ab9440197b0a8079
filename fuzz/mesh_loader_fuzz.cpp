// libFuzzer target: the mesh loader (assimp, then welding, topology and the
// checks). The bytes are written to a file whose extension is picked by the
// first byte (STL, OBJ, PLY, OFF); loading must either succeed or raise
// InputError naming the file.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "mesh/mesh_loader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size == 0) return 0;
    static const char* extensions[] = {".stl", ".obj", ".ply", ".off"};
    const std::string path =
        "/tmp/sinterdem_fuzz_" + std::to_string(getpid()) + extensions[data[0] % 4];
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
    try {
        sinterdem::load_mesh(path, {});
    } catch (const sinterdem::InputError&) {
    }
    return 0;
}
