// Embree, CGAL's AABB tree and brute force return the same candidate triangles.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/random.hpp"
#include "mesh/candidate_search.hpp"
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
