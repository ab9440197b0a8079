// libFuzzer target: meshes built from the fuzzer's bytes as a recipe, so that
// every input is a file of the right shape (STL ASCII or binary, OBJ, PLY ASCII
// or binary, OFF) whose parts are the fuzzer's to choose: the counts the header
// states against the records that follow, the vertices (any bits, NaN and
// infinities included), the corners of each face (any number, any index,
// negative or past the vertices) and where the file is cut off. Loading must
// succeed or raise InputError; anything else (a crash, a sanitizer report) is a
// bug.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "mesh/mesh_loader.hpp"

namespace {

// Reads the recipe's fields from the bytes, zeros once they run out.
class Recipe {
  public:
    Recipe(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
    std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
    std::int32_t index(std::int32_t vertices) {
        // Mostly valid, sometimes one past, negative or far away.
        const std::uint8_t kind = byte();
        const std::int32_t pick = vertices > 0 ? byte() % vertices : 0;
        switch (kind % 8) {
            case 0:
                return vertices;
            case 1:
                return -1 - byte();
            case 2:
                return 0x7fffffff - byte();
            default:
                return pick;
        }
    }
    float coordinate() {
        std::uint32_t bits = 0;
        for (int k = 0; k < 4; ++k) bits = bits << 8 | byte();
        if ((bits & 0xff) < 200)
            return static_cast<float>(static_cast<std::int16_t>(bits >> 16)) / 64;
        float f;
        std::memcpy(&f, &bits, sizeof f);  // any bits: NaN, infinities, denormals
        return f;
    }

  private:
    const std::uint8_t* data_;
    std::size_t size_, at_ = 0;
};

struct Face {
    std::vector<std::int32_t> corners;
};

std::string text(float f) {
    std::ostringstream out;
    out.precision(9);
    out << f;
    return out.str();
}

template <class T>
void put(std::string& s, T v) {
    s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    Recipe r(data, size);
    const int format = r.byte() % 6;
    const std::int32_t vertices = r.byte() % 12;
    const std::int32_t faces = r.byte() % 10;
    // The counts a header states may differ from the records written.
    const std::int32_t stated_vertices = r.byte() % 4 == 0 ? vertices + r.byte() % 3 - 1 : vertices;
    const std::int32_t stated_faces = r.byte() % 4 == 0 ? faces + r.byte() % 3 - 1 : faces;
    std::vector<float> xyz;
    for (std::int32_t v = 0; v < vertices * 3; ++v) xyz.push_back(r.coordinate());
    std::vector<Face> face_list;
    for (std::int32_t f = 0; f < faces; ++f) {
        const std::uint8_t n = r.byte();
        Face face;
        const int corners = n % 16 < 12 ? 3 : n % 16 == 12 ? 4 : n % 7;
        for (int c = 0; c < corners; ++c) face.corners.push_back(r.index(vertices));
        face_list.push_back(face);
    }
    std::string file, ext;
    switch (format) {
        case 0: {  // STL ASCII: one facet per face, its first three corners
            ext = ".stl";
            file = "solid fuzz\n";
            for (const Face& f : face_list) {
                file += " facet normal 0 0 1\n  outer loop\n";
                for (std::size_t c = 0; c < f.corners.size() && c < 3; ++c) {
                    const std::int32_t i = f.corners[c];
                    const bool ok = i >= 0 && i < vertices;
                    file += "   vertex " +
                            (ok ? text(xyz[3 * i]) + " " + text(xyz[3 * i + 1]) + " " +
                                      text(xyz[3 * i + 2])
                                : std::string("1 2 3")) +
                            "\n";
                }
                file += "  endloop\n endfacet\n";
            }
            file += "endsolid fuzz\n";
            break;
        }
        case 1: {  // STL binary with a stated count
            ext = ".stl";
            file.assign(80, ' ');
            put(file, static_cast<std::uint32_t>(stated_faces));
            for (const Face& f : face_list) {
                for (int k = 0; k < 3; ++k) put(file, 0.0f);
                for (int c = 0; c < 3; ++c) {
                    const std::int32_t i =
                        c < static_cast<int>(f.corners.size()) ? f.corners[c] : 0;
                    for (int k = 0; k < 3; ++k)
                        put(file, i >= 0 && i < vertices ? xyz[3 * i + k] : 1.0f);
                }
                put(file, std::uint16_t{0});
            }
            break;
        }
        case 2: {  // OBJ: 1-based indices, negative ones relative
            ext = ".obj";
            for (std::int32_t v = 0; v < vertices; ++v)
                file += "v " + text(xyz[3 * v]) + " " + text(xyz[3 * v + 1]) + " " +
                        text(xyz[3 * v + 2]) + "\n";
            for (const Face& f : face_list) {
                file += "f";
                for (std::int32_t i : f.corners)
                    file += " " + std::to_string(i >= 0 ? std::int64_t{i} + 1 : std::int64_t{i});
                file += "\n";
            }
            break;
        }
        case 3:
        case 4: {  // PLY, ASCII or binary, with stated counts
            ext = ".ply";
            const bool binary = format == 4;
            file = std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
                   " 1.0\nelement vertex " + std::to_string(stated_vertices) +
                   "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                   std::to_string(stated_faces) +
                   "\nproperty list uchar int vertex_indices\nend_header\n";
            for (std::int32_t v = 0; v < vertices; ++v)
                for (int k = 0; k < 3; ++k) {
                    if (binary)
                        put(file, xyz[3 * v + k]);
                    else
                        file += text(xyz[3 * v + k]) + (k == 2 ? "\n" : " ");
                }
            for (const Face& f : face_list) {
                if (binary) {
                    put(file, static_cast<std::uint8_t>(f.corners.size()));
                    for (std::int32_t i : f.corners) put(file, i);
                } else {
                    file += std::to_string(f.corners.size());
                    for (std::int32_t i : f.corners) file += " " + std::to_string(i);
                    file += "\n";
                }
            }
            break;
        }
        default: {  // OFF with stated counts
            ext = ".off";
            file = "OFF\n" + std::to_string(stated_vertices) + " " + std::to_string(stated_faces) +
                   " 0\n";
            for (std::int32_t v = 0; v < vertices; ++v)
                file += text(xyz[3 * v]) + " " + text(xyz[3 * v + 1]) + " " + text(xyz[3 * v + 2]) +
                        "\n";
            for (const Face& f : face_list) {
                file += std::to_string(f.corners.size());
                for (std::int32_t i : f.corners) file += " " + std::to_string(i);
                file += "\n";
            }
        }
    }
    // Cut short, now and then.
    const std::uint8_t cut = r.byte();
    if (cut % 5 == 0 && !file.empty()) file.resize(file.size() * (cut % 97) / 97);
    const std::string path = "/tmp/sinterdem_structure_fuzz_" + std::to_string(getpid()) + ext;
    std::ofstream(path, std::ios::binary)
        .write(file.data(), static_cast<std::streamsize>(file.size()));
    try {
        sinterdem::load_mesh(path, {});
    } catch (const sinterdem::InputError&) {
    }
    return 0;
}
