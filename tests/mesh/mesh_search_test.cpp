// Embree, CGAL's AABB tree and brute force return the same candidate triangles.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/random.hpp"
#include "mesh/candidate_search.hpp"
#include "mesh/closest_point.hpp"
#include "mesh/mesh_loader.hpp"
#include "mesh/shapes.hpp"

using namespace sinterdem;

namespace {

void expect_same_candidates(const TriangleMesh& m, double range, int queries) {
    auto embree = make_search(m, SearchBackend::embree);
    auto cgal = make_search(m, SearchBackend::cgal);
    auto brute = make_search(m, SearchBackend::brute_force);
    Random rnd(11);
    std::size_t total = 0;
    for (int q = 0; q < queries; ++q) {
        // Near a random vertex, so that most queries meet a few triangles.
        const Vec3& v = m.vertices[static_cast<std::size_t>(rnd.next() % m.vertices.size())];
        const Vec3 x = v + Vec3(rnd.uniform(-2, 2), rnd.uniform(-2, 2), rnd.uniform(-2, 2)) * range;
        std::vector<std::uint32_t> a, b, c;
        embree->query(x, range, a);
        cgal->query(x, range, b);
        brute->query(x, range, c);
        EXPECT_EQ(a, c) << "embree, query " << q;
        EXPECT_EQ(b, c) << "cgal, query " << q;
        total += c.size();
        // Each hit carries the triangle's closest point, as computed on its own.
        for (const auto* search : {embree.get(), cgal.get(), brute.get()}) {
            std::vector<SearchHit> hits;
            search->query_hits(x, range, hits);
            ASSERT_EQ(hits.size(), c.size());
            for (const SearchHit& h : hits) {
                const ClosestPoint p = closest_point_on_triangle(
                    x, m.corner(h.triangle, 0), m.corner(h.triangle, 1), m.corner(h.triangle, 2));
                EXPECT_EQ(h.closest.point, p.point) << "query " << q;
                EXPECT_EQ(h.closest.region, p.region);
                EXPECT_EQ(h.closest.index, p.index);
            }
        }
    }
    EXPECT_GT(total, static_cast<std::size_t>(queries));  // the queries do find triangles
}

}  // namespace

TEST(mesh_search, three_backends_agree_on_an_irregular_mesh) {
    const TriangleMesh m = rectangle_mesh(0, 0.2, 0, 0.1, 0, 40, 20, 0.35, 5);
    expect_same_candidates(m, 0.01, 2000);
}

TEST(mesh_search, three_backends_agree_on_the_cad_chute) {
    const auto chute = std::filesystem::path(SINTERDEM_SOURCE_DIR) / ".." / "shared" / "meshes" /
                       "simple_chute.stl";
    if (!std::filesystem::exists(chute)) GTEST_SKIP() << "shared/meshes is not beside the project";
    const TriangleMesh m = load_mesh(chute.string(), {});
    expect_same_candidates(m, 0.006, 2000);
}

// within() rejects a triangle whose box lies beyond the range before it
// computes the closest point: it must agree with the closest point's
// distance everywhere, also for a flat triangle in an axis plane (its box is
// the plane itself) and for points at the range's edge, just inside and just
// outside it.
TEST(mesh_search, within_agrees_with_the_distance_to_the_closest_point) {
    TriangleMesh m = box_mesh(Vec3(0, 0, 0), Vec3(0.1, 0.08, 0.06), 2, false);
    append_mesh(m, rectangle_mesh(0, 0.05, 0, 0.05, 0.02, 3, 3, 0.3, 7));  // slanted corners
    Random rnd(5);
    const double range = 0.006;
    int near_edge = 0, agreed_in = 0;
    for (int q = 0; q < 20000; ++q) {
        const auto t = static_cast<std::uint32_t>(rnd.next() % m.triangles.size());
        Vec3 x(rnd.uniform(-0.02, 0.12), rnd.uniform(-0.02, 0.1), rnd.uniform(-0.02, 0.08));
        const ClosestPoint c =
            closest_point_on_triangle(x, m.corner(t, 0), m.corner(t, 1), m.corner(t, 2));
        if (q % 2 == 0 && (x - c.point).norm() > 0) {
            // At the edge of the range: a hair inside or outside.
            const double at = range * (q % 4 == 0 ? 1 - 1e-12 : 1 + 1e-12);
            x = c.point + at * (x - c.point).normalized();
            ++near_edge;
        }
        const ClosestPoint d =
            closest_point_on_triangle(x, m.corner(t, 0), m.corner(t, 1), m.corner(t, 2));
        const bool expected = (d.point - x).squaredNorm() < range * range;
        EXPECT_EQ(within(m, t, x, range), expected) << "triangle " << t << ", query " << q;
        agreed_in += expected;
    }
    EXPECT_GT(near_edge, 5000);
    EXPECT_GT(agreed_in, 2000);  // not only far points
}
