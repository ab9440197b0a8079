// Loading meshes with assimp: formats agree, welding, checks by triangle, bad input.
#include "mesh/mesh_loader.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "core/error.hpp"
#include "mesh/closest_point.hpp"
#include "mesh/mesh_writer.hpp"
#include "mesh/shapes.hpp"

using namespace sinterdem;
namespace fs = std::filesystem;

namespace {

fs::path temp(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_mesh_test";
    fs::create_directories(dir);
    return dir / name;
}

std::string error_of(const std::string& path, const MeshTransform& t = {}) {
    try {
        load_mesh(path, t);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// A PLY header of `vertices` float vertices and `faces` faces (a uchar count
// and int corners), ASCII or binary little-endian.
std::string ply_header(bool binary, int vertices, int faces) {
    return std::string("ply\nformat ") + (binary ? "binary_little_endian" : "ascii") +
           " 1.0\nelement vertex " + std::to_string(vertices) +
           "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
           std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

// A binary PLY of the unit triangle whose one face has the corners `corners`
// (with the count 3 written before them, whatever their number).
void write_binary_triangle(const fs::path& path, const std::vector<std::int32_t>& corners) {
    std::ofstream ply(path, std::ios::binary);
    ply << ply_header(true, 3, 1);
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    ply.write(reinterpret_cast<const char*>(v), sizeof v);
    const unsigned char n = 3;
    ply.write(reinterpret_cast<const char*>(&n), 1);
    ply.write(reinterpret_cast<const char*>(corners.data()),
              static_cast<std::streamsize>(corners.size() * sizeof(std::int32_t)));
}

}  // namespace

TEST(closest_point, face_edge_and_vertex_regions) {
    const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
    auto f = closest_point_on_triangle(Vec3(0.2, 0.2, 1), a, b, c);
    EXPECT_EQ(f.region, Region::face);
    EXPECT_TRUE(f.point.isApprox(Vec3(0.2, 0.2, 0)));
    auto e = closest_point_on_triangle(Vec3(0.5, -1, 0.3), a, b, c);
    EXPECT_EQ(e.region, Region::edge);
    EXPECT_EQ(e.index, 0);
    EXPECT_TRUE(e.point.isApprox(Vec3(0.5, 0, 0)));
    auto h = closest_point_on_triangle(Vec3(1, 1, 0), a, b, c);  // beyond the hypotenuse
    EXPECT_EQ(h.region, Region::edge);
    EXPECT_EQ(h.index, 1);
    auto v = closest_point_on_triangle(Vec3(-1, -1, 0), a, b, c);
    EXPECT_EQ(v.region, Region::vertex);
    EXPECT_EQ(v.index, 0);
}

TEST(mesh_loading, stl_ascii_binary_obj_and_ply_give_the_same_triangles) {
    const TriangleMesh m = rectangle_mesh(0, 0.25, 0, 0.125, 0.5, 6, 4, 0.3, 3);
    std::vector<TriangleMesh> loaded;
    const std::vector<std::pair<MeshFormat, std::string>> formats = {
        {MeshFormat::stl_ascii, "a.stl"},
        {MeshFormat::stl_binary, "b.stl"},
        {MeshFormat::obj, "c.obj"},
        {MeshFormat::ply, "d.ply"}};
    for (const auto& [format, name] : formats) {
        write_mesh(m, temp(name).string(), format);
        loaded.push_back(load_mesh(temp(name).string(), {}));
    }
    for (const auto& l : loaded) {
        ASSERT_EQ(l.triangles.size(), m.triangles.size());
        ASSERT_EQ(l.vertices.size(),
                  m.vertices.size());  // STL soups are welded back to shared vertices
        for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
            for (int k = 0; k < 3; ++k)  // binary STL stores floats: 1e-7 relative
                EXPECT_LT((l.corner(t, k) - m.corner(t, k)).norm(), 1e-7) << "triangle " << t;
    }
}

TEST(mesh_loading, units_and_transform_are_applied) {
    TriangleMesh m = rectangle_mesh(0, 100, 0, 50, 0, 2, 1);  // in mm
    write_mesh(m, temp("mm.obj").string(), MeshFormat::obj);
    MeshTransform t;
    t.scale = unit_scale("mm", "test");
    t.rotation_deg = Vec3(0, 0, 90);
    t.translation = Vec3(1, 2, 3);
    const TriangleMesh l = load_mesh(temp("mm.obj").string(), t);
    // (100, 50, 0) mm -> (0.1, 0.05, 0) m -> rotated (-0.05, 0.1, 0) -> + (1, 2, 3)
    bool found = false;
    for (const auto& v : l.vertices) found |= (v - Vec3(0.95, 2.1, 3)).norm() < 1e-12;
    EXPECT_TRUE(found);
    EXPECT_NE(error_of(temp("mm.obj").string(), t), "x");  // loads
    EXPECT_THROW(unit_scale("furlong", "walls[0].units"), InputError);
}

TEST(mesh_loading, open_sheet_warns_by_triangle_and_closed_box_is_clean) {
    LoadReport sheet;
    const TriangleMesh m = rectangle_mesh(0, 1, 0, 1, 0, 3, 3);
    write_mesh(m, temp("sheet.stl").string(), MeshFormat::stl_ascii);
    load_mesh(temp("sheet.stl").string(), {}, &sheet);
    EXPECT_EQ(count(sheet.issues, MeshIssue::open_edge), 12u);  // the boundary of a 3 x 3 grid
    EXPECT_NE(sheet.issues[0].message.find("sheet.stl: triangle "), std::string::npos);

    LoadReport box;
    TriangleMesh b = box_mesh(Vec3::Zero(), Vec3(1, 1, 1), 2, false);
    b.source = "box";
    clean_mesh(b, 1e-9, box);
    EXPECT_GT(box.welded_vertices, 0u);  // the faces' shared edges
    EXPECT_EQ(count(box.issues, MeshIssue::open_edge), 0u);
    EXPECT_EQ(count(box.issues, MeshIssue::inconsistent_orientation), 0u);
    EXPECT_EQ(count(box.issues, MeshIssue::self_intersection), 0u);
}

TEST(mesh_loading, flipped_duplicate_degenerate_and_crossing_triangles_are_reported) {
    TriangleMesh m = rectangle_mesh(0, 1, 0, 1, 0, 2, 2);
    std::swap(m.triangles[3][0], m.triangles[3][1]);  // flipped
    m.triangles.push_back(m.triangles[0]);            // duplicate
    m.vertices.emplace_back(0.5, 0.5, 0);             // (same place as the centre vertex)
    m.triangles.push_back({0, 1, static_cast<std::uint32_t>(m.vertices.size() - 1)});
    m.vertices.emplace_back(0.25, 0.25, -0.5);  // a triangle piercing the sheet
    m.vertices.emplace_back(0.3, 0.2, 0.5);
    m.vertices.emplace_back(0.2, 0.3, 0.5);
    const auto n = static_cast<std::uint32_t>(m.vertices.size());
    m.triangles.push_back({n - 3, n - 2, n - 1});
    m.vertices.emplace_back(2, 2, 2);
    m.triangles.push_back({n, n, 1});  // collapsed
    LoadReport r;
    m.source = "made.stl";
    clean_mesh(m, 1e-9, r);
    // The copy, and the triangle whose third vertex welds onto the centre vertex.
    EXPECT_EQ(count(r.issues, MeshIssue::duplicate), 2u);
    EXPECT_EQ(count(r.issues, MeshIssue::degenerate), 1u);
    EXPECT_GE(count(r.issues, MeshIssue::inconsistent_orientation), 1u);
    EXPECT_GE(count(r.issues, MeshIssue::self_intersection), 1u);
}

TEST(mesh_loading, bad_files_name_the_file) {
    EXPECT_NE(
        error_of("/nonexistent/chute.stl").find("/nonexistent/chute.stl: mesh file not found"),
        std::string::npos);
    std::ofstream(temp("garbage.stl")) << "this is not a mesh \x01\x02\x03 at all";
    EXPECT_NE(error_of(temp("garbage.stl").string()).find("garbage.stl"), std::string::npos);
    std::ofstream(temp("empty.obj")) << "# nothing\n";
    EXPECT_NE(error_of(temp("empty.obj").string()).find("empty.obj"), std::string::npos);
    std::ofstream(temp("flat.obj")) << "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n";
    EXPECT_NE(error_of(temp("flat.obj").string()).find("degenerate"), std::string::npos);
    std::ofstream(temp("nan.obj")) << "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n";
    const std::string m = error_of(temp("nan.obj").string());
    EXPECT_NE(m.find("nan.obj"), std::string::npos) << m;
}

// A face whose vertex index is past the vertex count (or negative, in binary
// PLY) is refused naming the file, for every format that can hold one.
TEST(mesh_loading, a_face_index_past_the_vertices_is_refused) {
    const std::string three = "0 0 0\n1 0 0\n0 1 0\n";
    std::ofstream(temp("past.ply")) << ply_header(false, 3, 1) << three << "3 0 1 7\n";
    std::ofstream(temp("past.off")) << "OFF\n3 1 0\n" << three << "3 0 1 3\n";
    std::ofstream(temp("past.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
    write_binary_triangle(temp("negative.ply"), {0, 1, -5});
    for (const char* name : {"past.ply", "past.off", "past.obj", "negative.ply"}) {
        const std::string m = error_of(temp(name).string());
        EXPECT_NE(m.find(name), std::string::npos) << name << ": " << m;
        EXPECT_NE(m.find("index"), std::string::npos) << name << ": " << m;
    }
}

// An ASCII STL cut short (a copy interrupted, a disk full) was read as the
// triangles before the cut; a binary one of any header still loads.
TEST(mesh_loading, a_truncated_ascii_stl_is_refused) {
    const TriangleMesh m = rectangle_mesh(0, 0.25, 0, 0.125, 0.5, 6, 4, 0.3, 3);
    write_mesh(m, temp("whole.stl").string(), MeshFormat::stl_ascii);
    write_mesh(m, temp("binary.stl").string(), MeshFormat::stl_binary);
    std::ifstream in(temp("whole.stl"));
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(temp("cut.stl")) << text.substr(0, text.size() * 2 / 3);
    EXPECT_EQ(load_mesh(temp("whole.stl").string(), {}).triangles.size(), m.triangles.size());
    EXPECT_EQ(load_mesh(temp("binary.stl").string(), {}).triangles.size(), m.triangles.size());
    const std::string e = error_of(temp("cut.stl").string());
    EXPECT_NE(e.find("cut.stl: an ASCII STL without its closing \"endsolid\""), std::string::npos)
        << e;
}

// A PLY file cut within its header kept assimp's reader from ever returning
// (found by fuzz/mesh_structure_fuzz).
TEST(mesh_loading, a_ply_header_cut_short_is_refused) {
    std::ofstream(temp("header_cut.ply"))
        << ply_header(false, 9, 5).substr(0, ply_header(false, 9, 5).find("vertex_indices") + 8);
    const std::string e = error_of(temp("header_cut.ply").string());
    EXPECT_NE(e.find("header_cut.ply: a PLY header without its end_header line"), std::string::npos)
        << e;
}

// A PLY face with no corners made assimp's triangulation abort the process
// (an assertion; found by fuzz/mesh_structure_fuzz).
TEST(mesh_loading, a_face_without_corners_is_refused) {
    std::ofstream(temp("no_corners.ply")) << ply_header(false, 3, 1) << "0 0 0\n1 0 0\n0 1 0\n0\n";
    const std::string e = error_of(temp("no_corners.ply").string());
    EXPECT_NE(e.find("no_corners.ply: face 0 has no corners"), std::string::npos) << e;
}

// A PLY body cut short: assimp's reader took all 24 GB of this machine on a
// 241-byte ASCII file of this kind (found by fuzz/mesh_structure_fuzz). ASCII
// and binary, each cut within its records, are refused; whole, they load.
TEST(mesh_loading, a_ply_body_cut_short_is_refused) {
    const TriangleMesh m = rectangle_mesh(0, 0.25, 0, 0.125, 0.5, 6, 4, 0.3, 3);
    write_mesh(m, temp("whole.ply").string(), MeshFormat::ply);
    EXPECT_EQ(load_mesh(temp("whole.ply").string(), {}).triangles.size(), m.triangles.size());
    std::ifstream in(temp("whole.ply"), std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(temp("cut_body.ply"), std::ios::binary) << text.substr(0, text.size() * 3 / 4);
    std::string e = error_of(temp("cut_body.ply").string());
    EXPECT_NE(e.find("cut_body.ply: the file ends"), std::string::npos) << e;
    write_binary_triangle(temp("cut_binary.ply"), {0, 1});  // the third corner is missing
    e = error_of(temp("cut_binary.ply").string());
    EXPECT_NE(e.find("cut_binary.ply: the file ends within element face 0"), std::string::npos)
        << e;
}

TEST(mesh_loading, cad_triangle_soup_chute_is_welded) {
    const fs::path chute =
        fs::path(SINTERDEM_SOURCE_DIR) / ".." / "shared" / "meshes" / "simple_chute.stl";
    if (!fs::exists(chute)) GTEST_SKIP() << "shared/meshes is not beside the project";
    LoadReport r;
    const TriangleMesh m = load_mesh(chute.string(), {}, &r);
    EXPECT_EQ(r.file_triangles, 1616u);
    EXPECT_EQ(m.triangles.size(), 1616u);
    EXPECT_GT(r.welded_vertices, 0u);
    // 1616 triangles of a connected sheet share their edges: about 3/2 per triangle, not 3.
    EXPECT_LT(m.edges.size(), 2 * m.triangles.size());
    EXPECT_LT(count(r.issues, MeshIssue::open_edge), m.edges.size() / 4);
    EXPECT_GT(count(r.issues, MeshIssue::open_edge), 0u);  // a chute is an open sheet
}
