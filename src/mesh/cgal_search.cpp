// Candidate triangles from CGAL's AABB tree: the boxes that meet the query
// cube, then the exact distance test.
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <algorithm>
#include <iterator>

#include "mesh/candidate_search.hpp"

namespace sinterdem {
namespace {

using K = CGAL::Simple_cartesian<double>;
using Triangle = K::Triangle_3;

// Triangles carry their index so the primitive id is the triangle number.
struct IndexedTriangle {
    Triangle triangle;
    std::uint32_t index;
};
using Iterator = std::vector<IndexedTriangle>::const_iterator;

struct Primitive {
    using Id = std::uint32_t;
    using Point = K::Point_3;
    using Datum = Triangle;
    Primitive() = default;
    explicit Primitive(Iterator it) : triangle_(it->triangle), id_(it->index) {}
    const Datum& datum() const { return triangle_; }
    Id id() const { return id_; }
    Point reference_point() const { return triangle_.vertex(0); }

  private:
    Triangle triangle_;
    Id id_ = 0;
};

using Traits = CGAL::AABB_traits<K, Primitive>;
using Tree = CGAL::AABB_tree<Traits>;

class CgalSearch : public CandidateSearch {
  public:
    explicit CgalSearch(const TriangleMesh& m) : mesh_(m) {
        auto p = [&](std::uint32_t v) {
            return K::Point_3(m.vertices[v].x(), m.vertices[v].y(), m.vertices[v].z());
        };
        for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
            triangles_.push_back(
                {Triangle(p(m.triangles[t][0]), p(m.triangles[t][1]), p(m.triangles[t][2])), t});
        tree_.insert(triangles_.cbegin(), triangles_.cend());
        tree_.build();
    }

    void query_hits(const Vec3& x, double range, std::vector<SearchHit>& out) const override {
        const CGAL::Bbox_3 box(x.x() - range, x.y() - range, x.z() - range, x.x() + range,
                               x.y() + range, x.z() + range);
        std::vector<std::uint32_t> hits;
        tree_.all_intersected_primitives(box, std::back_inserter(hits));
        std::sort(hits.begin(), hits.end());
        ClosestPoint c{};
        for (auto t : hits)
            if (within(mesh_, t, x, range, &c)) out.push_back({t, c});
    }

  private:
    const TriangleMesh& mesh_;
    std::vector<IndexedTriangle> triangles_;
    Tree tree_;
};

}  // namespace

std::unique_ptr<CandidateSearch> make_cgal_search(const TriangleMesh& mesh) {
    return std::make_unique<CgalSearch>(mesh);
}

}  // namespace sinterdem
