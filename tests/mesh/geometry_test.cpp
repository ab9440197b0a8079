// The committed equipment meshes of geometry/ load cleanly, are what
// tools/make_geometry writes, and the closed ones are closed and outward.
#include <gtest/gtest.h>

#include "../read_file.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "mesh/mesh_loader.hpp"

using namespace sinterdem;
namespace fs = std::filesystem;
using sinterdem::testing::read_file;

namespace {

// Volume enclosed by the triangles (positive when they face outward).
double signed_volume(const TriangleMesh& m) {
    double v = 0;
    for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
        v += m.corner(t, 0).dot(m.corner(t, 1).cross(m.corner(t, 2))) / 6;
    return v;
}

}  // namespace

TEST(geometry, committed_meshes_are_what_make_geometry_writes) {
    const fs::path tmp = fs::temp_directory_path() / "sinterdem_geometry";
    fs::remove_all(tmp);
    for (const char* sub : {"pour", "aor", "charging"}) fs::create_directories(tmp / sub);
    ASSERT_EQ(
        std::system(
            (std::string(SINTERDEM_MAKE_GEOMETRY) + " " + tmp.string() + " > /dev/null").c_str()),
        0);
    std::size_t files = 0;
    for (const auto& e : fs::recursive_directory_iterator(tmp)) {
        if (!e.is_regular_file()) continue;
        const fs::path committed =
            fs::path(SINTERDEM_SOURCE_DIR) / "geometry" / fs::relative(e.path(), tmp);
        EXPECT_EQ(read_file(e.path()), read_file(committed))
            << committed << " differs from tools/make_geometry";
        ++files;
    }
    EXPECT_EQ(files, 9u);
    fs::remove_all(tmp);
}

TEST(geometry, meshes_load_and_the_bar_is_a_closed_outward_solid) {
    for (const auto& e :
         fs::recursive_directory_iterator(fs::path(SINTERDEM_SOURCE_DIR) / "geometry")) {
        if (e.path().extension() != ".stl") continue;
        LoadReport r;
        MeshTransform mm;
        mm.scale = 1e-3;
        const TriangleMesh m = load_mesh(e.path().string(), mm, &r);
        EXPECT_EQ(count(r.issues, MeshIssue::inconsistent_orientation), 0u) << e.path();
        EXPECT_EQ(count(r.issues, MeshIssue::self_intersection), 0u) << e.path();
        EXPECT_EQ(count(r.issues, MeshIssue::degenerate), 0u) << e.path();
        if (e.path().filename() == "bar_70x20.stl") {
            EXPECT_TRUE(r.issues.empty()) << r.issues.front().message;
            EXPECT_NEAR(signed_volume(m), 0.6 * 0.07 * 0.02, 1e-12);  // 600 x 70 x 20 mm
        }
    }
}
