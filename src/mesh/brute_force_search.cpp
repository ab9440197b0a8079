#include <algorithm>

#include "core/error.hpp"
#include "core/vec3.hpp"
#include "mesh/candidate_search.hpp"
#include "mesh/closest_point.hpp"

namespace sinterdem {

bool within(const TriangleMesh& m, std::uint32_t t, const Vec3& x, double range,
            ClosestPoint* closest) {
    const Vec3 &a = m.corner(t, 0), &b = m.corner(t, 1), &c = m.corner(t, 2);
    // The closest point lies in the triangle's box: a point farther than the
    // range from the box (narrowed by a hair for the rounding of the closest
    // point) is not within it. Most of a search's triangles are rejected so,
    // without the closest point (a box's walls, for a sphere inside it: in
    // the pour case, within() and its closest points had 7% of the samples,
    // now within() alone 3.6%).
    const Vec3 lo = a.cwiseMin(b).cwiseMin(c), hi = a.cwiseMax(b).cwiseMax(c);
    const Vec3 hair = Vec3::Constant(1e-12 * (hi - lo).maxCoeff() + 1e-300);
    if (box_distance2(x, lo - hair, hi + hair) >= range * range) return false;
    const ClosestPoint p = closest_point_on_triangle(x, a, b, c);
    const bool near = (p.point - x).squaredNorm() < range * range;
    if (near && closest) *closest = p;
    return near;
}

SearchBackend parse_backend(const std::string& name) {
    if (name == "embree") return SearchBackend::embree;
    if (name == "cgal") return SearchBackend::cgal;
    if (name == "brute_force") return SearchBackend::brute_force;
    throw InputError("unknown mesh search \"" + name + "\" (embree, cgal, brute_force)");
}

std::unique_ptr<CandidateSearch> make_search(const TriangleMesh& mesh, SearchBackend backend) {
    switch (backend) {
        case SearchBackend::embree:
            return make_embree_search(mesh);
        case SearchBackend::cgal:
            return make_cgal_search(mesh);
        case SearchBackend::brute_force:
            return make_brute_force_search(mesh);
    }
    return make_brute_force_search(mesh);
}

namespace {
class BruteForceSearch : public CandidateSearch {
  public:
    explicit BruteForceSearch(const TriangleMesh& m) : mesh_(m) {}
    void query_hits(const Vec3& x, double range, std::vector<SearchHit>& out) const override {
        ClosestPoint c{};
        for (std::uint32_t t = 0; t < mesh_.triangles.size(); ++t)
            if (within(mesh_, t, x, range, &c)) out.push_back({t, c});
    }

  private:
    const TriangleMesh& mesh_;
};
}  // namespace

std::unique_ptr<CandidateSearch> make_brute_force_search(const TriangleMesh& mesh) {
    return std::make_unique<BruteForceSearch>(mesh);
}

}  // namespace sinterdem
