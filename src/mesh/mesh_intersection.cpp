#include "mesh/mesh_intersection.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <list>

namespace sinterdem {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Kernel::Point_3 point(const Vec3& v) {
    return {v.x(), v.y(), v.z()};
}

std::vector<Triangle> triangles_of(const TriangleMesh& m) {
    std::vector<Triangle> out;
    out.reserve(m.triangles.size());
    for (std::uint32_t t = 0; t < m.triangles.size(); ++t)
        out.emplace_back(point(m.corner(t, 0)), point(m.corner(t, 1)), point(m.corner(t, 2)));
    return out;
}

}  // namespace

std::optional<std::pair<std::uint32_t, std::uint32_t>> first_crossing(const TriangleMesh& a,
                                                                      const TriangleMesh& b) {
    const std::vector<Triangle> ta = triangles_of(a), tb = triangles_of(b);
    if (ta.empty() || tb.empty()) return {};
    Tree tree(tb.begin(), tb.end());
    for (std::uint32_t k = 0; k < ta.size(); ++k) {
        if (ta[k].is_degenerate()) continue;
        if (auto hit = tree.any_intersected_primitive(ta[k]))
            return std::make_pair(k, static_cast<std::uint32_t>(*hit - tb.begin()));
    }
    return {};
}

TriangleMesh shrunk(const TriangleMesh& m, double margin) {
    TriangleMesh out = m;
    Vec3 c = Vec3::Zero();
    for (const auto& v : m.vertices) c += v;
    c /= static_cast<double>(std::max<std::size_t>(1, m.vertices.size()));
    for (auto& v : out.vertices) v = c + (1 - margin) * (v - c);
    return out;
}

}  // namespace sinterdem
