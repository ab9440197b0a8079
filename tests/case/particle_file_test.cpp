// Particles from a file ([initial]): the format round-trips exactly, a case built
// from it holds the same spheres, and the overlap checks accept what is within
// the tolerance and refuse what is beyond it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../test_folder.hpp"
#include "case/case.hpp"
#include "case/particle_file.hpp"
#include "core/error.hpp"

namespace fs = std::filesystem;
using namespace sinterdem;

namespace {

const char* case_text = R"(
[run]
duration = "0.01 s"
dt = "auto"
[[materials]]
name = "feed"
density = "2500 kg/m^3"
[[materials]]
name = "coke"
density = "1100 kg/m^3"
[contact]
voigt_normal = { stiffness = "2000 N/m", restitution = 0.5 }
[[walls]]
name = "floor"
type = "plane"
point = [0, 0, 0]
normal = [0, 0, 1]
[initial]
file = "bed.csv"
units = "mm"
)";

fs::path folder() {
    return sinterdem::testing::test_folder("sinterdem_particle_file");
}

std::vector<FileParticle> two_spheres(double gap_mm) {
    FileParticle a, b;
    a.x = Vec3(0, 0, 0.01);
    b.x = Vec3(0.008 + gap_mm * 1e-3, 0, 0.01);
    a.radius = b.radius = 0.004;
    a.line = 2;
    b.line = 3;
    return {a, b};
}

}  // namespace

TEST(particle_file, a_case_starts_from_the_file_with_its_materials_and_velocities) {
    const fs::path dir = folder();
    std::ofstream(dir / "bed.csv") << "# a comment\nx,y,z,diameter,material,vz\n"
                                   << "0,0,10,8,feed,-1.5\n20,0,10,6,coke,0\n";
    const Case c = parse_case(case_text, (dir / "case.toml").string());
    auto sim = build_simulation(c);
    const Particles& p = sim->world.particles;
    ASSERT_EQ(p.size(), 2u);
    EXPECT_DOUBLE_EQ(p.x[1].x(), 0.020);
    EXPECT_DOUBLE_EQ(p.radius[1], 0.003);
    EXPECT_EQ(p.cold.material[1], 1);
    EXPECT_DOUBLE_EQ(p.v[0].z(), -1.5);
    // The coke sphere's mass follows from its material's density.
    EXPECT_NEAR(p.mass(1), 1100 * 4.0 / 3.0 * M_PI * 0.003 * 0.003 * 0.003, 1e-15);
    // dt = auto is set by the lightest sphere in the file.
    EXPECT_LT(sim->world.dt, sim->world.contact_time(p.mass(1)).seconds / 49);
}

TEST(particle_file, written_state_reads_back_bit_for_bit) {
    const fs::path dir = folder();
    std::ofstream(dir / "bed.csv") << "x,y,z,diameter\n0.1,0.2,10.3,8\n20.7,0,10,6.1\n";
    const Case c = parse_case(case_text, (dir / "case.toml").string());
    auto sim = build_simulation(c);
    sim->world.run(50);
    write_particle_file((dir / "state.csv").string(), sim->world, material_names(c));
    const auto back = read_particle_file((dir / "state.csv").string(), 1.0, material_names(c));
    const Particles& p = sim->world.particles;
    ASSERT_EQ(back.size(), p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        EXPECT_EQ(back[i].x, p.x[i]);  // %.17g: exact
        EXPECT_EQ(back[i].radius, p.radius[i]);
        EXPECT_EQ(back[i].line, static_cast<int>(i) + 2);
    }
}

TEST(particle_file, overlap_within_the_tolerance_passes_and_beyond_it_names_both_lines) {
    // 0.1 mm overlap is 0.025 of the 4 mm radius: within 0.05, beyond 0.02.
    EXPECT_NO_THROW(check_particle_overlaps(two_spheres(-0.1), 0.05, "bed.csv"));
    try {
        check_particle_overlaps(two_spheres(-0.1), 0.02, "bed.csv");
        FAIL() << "an overlap beyond the tolerance was accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("bed.csv:3: the sphere overlaps the one of line 2"),
                  std::string::npos)
            << e.what();
    }
    EXPECT_NO_THROW(check_particle_overlaps(two_spheres(0.5), 0.0, "bed.csv"));
}

TEST(particle_file, many_random_spheres_are_checked_against_every_close_neighbour) {
    // A loose random packing with one overlapping pair planted: the hash grid
    // must find it wherever it is.
    std::vector<FileParticle> p;
    std::uint64_t s = 12345;
    auto uniform = [&] {
        s = s * 6364136223846793005ULL + 1442695040888963407ULL;
        return static_cast<double>(s >> 11) / 9007199254740992.0;
    };
    for (int k = 0; k < 2000; ++k) {
        FileParticle q;
        q.radius = 0.002 + 0.002 * uniform();
        q.x = Vec3(uniform(), uniform(), uniform()) * 0.5;
        q.line = k + 2;
        bool free = true;
        for (const auto& o : p) free = free && (o.x - q.x).norm() > o.radius + q.radius;
        if (free) p.push_back(q);
    }
    EXPECT_NO_THROW(check_particle_overlaps(p, 0.0, "bed.csv"));
    FileParticle planted = p[p.size() / 2];
    planted.x.x() += 0.5 * planted.radius;
    planted.line = 99999;
    p.push_back(planted);
    EXPECT_THROW(check_particle_overlaps(p, 0.05, "bed.csv"), InputError);
}
