#pragma once
// Particles read from a CSV file, to start a case from a bed made elsewhere (an
// earlier run's particles.csv, another code, a scan). The header names the
// columns: x, y, z and diameter are required, vx, vy, vz (m/s) and material (a
// name) are optional; lengths are in the file's units. Every row is checked:
// a number that does not parse, a non-finite value, a diameter that is not
// positive, an unknown material, two spheres overlapping by more than a fraction
// of the smaller radius, or a sphere cutting into a wall beyond that fraction are
// errors that name the file and the line.
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace sinterdem {

class World;

struct FileParticle {
    Vec3 x = Vec3::Zero(), v = Vec3::Zero();
    double radius = 0;           // m
    std::uint16_t material = 0;  // index into the case's materials
    int line = 0;                // in the file, for messages
};

// Reads the file; `scale` turns its lengths into metres; `materials` are the
// case's material names (a file without a material column uses the first).
std::vector<FileParticle> read_particle_file(const std::string& path, double scale,
                                             const std::vector<std::string>& materials);

// Throws InputError naming the two lines when two spheres overlap by more than
// `max_overlap` of the smaller radius.
void check_particle_overlaps(const std::vector<FileParticle>& p, double max_overlap,
                             const std::string& path);

// Throws InputError naming the line and the wall when a sphere cuts into one of
// the world's walls by more than `max_overlap` of its radius.
void check_particles_against_walls(const std::vector<FileParticle>& p, const World& w,
                                   double max_overlap, const std::string& path);

// Writes the world's particles in the same format, in metres (an atomic replace).
void write_particle_file(const std::string& path, const World& w,
                         const std::vector<std::string>& materials);

}  // namespace sinterdem
