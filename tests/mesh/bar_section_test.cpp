// Generated ventilation bars: every shape is a closed, manifold, outward mesh
// without self-intersections; its volume and surface area approach the exact
// ones as the resolution grows; written to STL and read back it gives the same
// triangles; bad shapes are refused with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/error.hpp"
#include "mesh/bar_section.hpp"
#include "mesh/inside_mesh.hpp"
#include "mesh/mesh_check.hpp"
#include "mesh/mesh_loader.hpp"
#include "mesh/mesh_writer.hpp"

using namespace sinterdem;
namespace fs = std::filesystem;

namespace {

constexpr double length = 0.3;  // m
const Vec3 from(-0.15, 0.16, 0.09), to(0.15, 0.16, 0.09), up(0, 1, 0);

BarShape shape(const std::string& kind, double width, double height, double radius = 0,
               double diameter = 0, const std::string& apex = "up", std::vector<Vec2> points = {}) {
    BarShape b;
    b.kind = kind;
    b.width = width;
    b.height = height;
    b.radius = radius;
    b.diameter = diameter;
    b.apex = apex;
    b.points = std::move(points);
    return b;
}

std::vector<BarShape> shapes(int segments) {
    std::vector<BarShape> out;
    auto add = [&](BarShape b) {
        b.segments = segments;
        out.push_back(b);
    };
    add(shape("rectangle", 0.06, 0.02));
    add(shape("rounded_rectangle", 0.06, 0.02, 0.006));
    add(shape("circle", 0, 0, 0, 0.039));
    add(shape("ellipse", 0.06, 0.025));
    add(shape("wedge", 0.06, 0.04, 0, 0, "up"));
    add(shape("wedge", 0.06, 0.04, 0, 0, "downstream"));
    // An L (not convex): the caps need a real triangulation.
    add(shape("polygon", 0, 0, 0, 0, "up",
              {{0, 0}, {0.04, 0}, {0.04, 0.01}, {0.01, 0.01}, {0.01, 0.03}, {0, 0.03}}));
    return out;
}

double volume(const TriangleMesh& m) {
    double v = 0;
    for (const auto& t : m.triangles)
        v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6;
    return v;
}

double surface(const TriangleMesh& m) {
    double a = 0;
    for (std::uint32_t t = 0; t < m.triangles.size(); ++t) a += m.area(t);
    return a;
}

}  // namespace

TEST(bar_section, every_shape_is_a_closed_manifold_outward_solid) {
    for (const auto& b : shapes(48)) {
        TriangleMesh m = extrude_section(bar_section(b), from, to, up);
        m.source = b.kind;
        EXPECT_TRUE(check_mesh(m).empty()) << b.kind << ": " << check_mesh(m).front().message;
        EXPECT_GT(volume(m), 0) << b.kind;
        const InsideMesh inside(m);  // refuses open or inside-out meshes
        const auto section = bar_section(b);
        Vec2 c = Vec2::Zero();
        for (const auto& p : section) c += p;  // inside for these shapes
        c /= static_cast<double>(section.size());
        if (b.kind == "polygon") c = Vec2(0.005, 0.005);
        EXPECT_TRUE(inside.contains(Vec3(0, 0.16 + c.y(), 0.09 - c.x()))) << b.kind;
        EXPECT_FALSE(inside.contains(Vec3(0, 0.16, 0.2))) << b.kind;
        EXPECT_FALSE(inside.contains(Vec3(0.16, 0.16, 0.09))) << b.kind;  // beyond the end
    }
}

TEST(bar_section, volume_and_area_converge_to_the_exact_shape) {
    // A polygon inscribed in a curve of n facets per turn misses a fraction of
    // about (2 pi / n)^2 / 6 of its area: the error bound shrinks as 1/n^2.
    for (int n : {16, 64, 256}) {
        const double bound = std::pow(2 * std::numbers::pi / n, 2) / 3;
        for (const auto& b : shapes(n)) {
            const TriangleMesh m = extrude_section(bar_section(b), from, to, up);
            const double v_exact = exact_section_area(b) * length;
            const double a_exact = 2 * exact_section_area(b) + exact_section_perimeter(b) * length;
            const bool curved = b.kind != "rectangle" && b.kind != "wedge" && b.kind != "polygon";
            const double tol = curved ? bound : 1e-12;
            EXPECT_NEAR(volume(m) / v_exact, 1, tol) << b.kind << " n = " << n;
            EXPECT_NEAR(surface(m) / a_exact, 1, tol) << b.kind << " n = " << n;
            if (curved) {
                EXPECT_LT(volume(m), v_exact) << b.kind;  // inscribed
            }
        }
    }
}

TEST(bar_section, stl_round_trip_gives_the_same_triangles) {
    const fs::path dir = fs::temp_directory_path() / "sinterdem_bar_stl";
    fs::create_directories(dir);
    for (const auto& b : shapes(24))
        for (MeshFormat f : {MeshFormat::stl_ascii, MeshFormat::stl_binary}) {
            const TriangleMesh m = extrude_section(bar_section(b), from, to, up);
            const std::string path = (dir / (b.kind + ".stl")).string();
            write_mesh(m, path, f);
            const TriangleMesh back = load_mesh(path, MeshTransform{});
            ASSERT_EQ(back.triangles.size(), m.triangles.size()) << b.kind;
            // Binary STL keeps floats: corners agree to float precision of 0.3 m.
            for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
                for (int k = 0; k < 3; ++k)
                    EXPECT_LT((back.corner(t, k) - m.corner(t, k)).norm(), 1e-7) << b.kind;
            EXPECT_NEAR(volume(back), volume(m), 1e-6 * volume(m)) << b.kind;
        }
    fs::remove_all(dir);
}

TEST(bar_section, wedge_apex_points_where_asked) {
    // The apex is the one corner alone on its side: its centroid lies a third of
    // the way from the base, so the centroid points away from the apex.
    auto centroid = [](const std::string& apex) {
        Vec2 c = Vec2::Zero();
        for (const auto& p : bar_section(shape("wedge", 0.06, 0.04, 0, 0, apex))) c += p / 3;
        return c;
    };
    const double third = 0.04 / 6;  // of the height, from the bounding box centre
    EXPECT_NEAR(centroid("up").y(), -third, 1e-12);
    EXPECT_NEAR(centroid("down").y(), third, 1e-12);
    EXPECT_NEAR(centroid("downstream").x(), -third, 1e-12);
    EXPECT_NEAR(centroid("upstream").x(), third, 1e-12);
}

TEST(bar_section, bad_shapes_are_refused_with_the_reason) {
    auto message = [](const BarShape& b) {
        try {
            bar_section(b);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_NE(message(shape("rectangle", 0, 0.02)).find("width"), std::string::npos);
    EXPECT_NE(message(shape("circle", 0, 0, 0, -0.01)).find("diameter must be positive"),
              std::string::npos);
    EXPECT_NE(message(shape("rounded_rectangle", 0.06, 0.02, 0.02)).find("radius"),
              std::string::npos);
    const BarShape bowtie =
        shape("polygon", 0, 0, 0, 0, "up", {{0, 0}, {0.02, 0.02}, {0.02, 0}, {0, 0.02}});
    EXPECT_NE(message(bowtie).find("crosses itself: edge 0-1 meets edge 2-3"), std::string::npos)
        << message(bowtie);
    EXPECT_NE(message(shape("polygon", 0, 0, 0, 0, "up", {{0, 0}, {0.01, 0}})).find("at least 3"),
              std::string::npos);
    EXPECT_THROW(
        extrude_section(bar_section(shape("circle", 0, 0, 0, 0.02)), from, to, Vec3(1, 0, 0)),
        InputError);  // up along the axis
    EXPECT_THROW(extrude_section(bar_section(shape("circle", 0, 0, 0, 0.02)), from, from, up),
                 InputError);  // no length
}
