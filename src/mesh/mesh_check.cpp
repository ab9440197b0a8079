#include "mesh/mesh_check.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <map>

namespace sinterdem {

const char* to_string(MeshIssue::Kind k) {
    static const char* names[] = {"degenerate",
                                  "duplicate",
                                  "open edge",
                                  "non-manifold edge",
                                  "inconsistent orientation",
                                  "self-intersection"};
    return names[k];
}

std::size_t count(const std::vector<MeshIssue>& issues, MeshIssue::Kind k) {
    return static_cast<std::size_t>(std::count_if(issues.begin(), issues.end(),
                                                  [k](const MeshIssue& i) { return i.kind == k; }));
}

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Surface = CGAL::Surface_mesh<Kernel::Point_3>;

// CGAL's test on the soup made into a surface mesh (face k = triangle k).
std::vector<std::pair<std::uint32_t, std::uint32_t>> self_intersections(const TriangleMesh& m) {
    namespace PMP = CGAL::Polygon_mesh_processing;
    std::vector<Kernel::Point_3> points;
    for (const auto& v : m.vertices) points.emplace_back(v.x(), v.y(), v.z());
    std::vector<std::vector<std::size_t>> polygons;
    for (const auto& t : m.triangles) polygons.push_back({t[0], t[1], t[2]});
    PMP::orient_polygon_soup(points, polygons);  // may duplicate points at non-manifold spots
    Surface surface;
    PMP::polygon_soup_to_polygon_mesh(points, polygons, surface);
    std::vector<std::pair<Surface::Face_index, Surface::Face_index>> pairs;
    if (surface.number_of_faces() == m.triangles.size())
        PMP::self_intersections(surface, std::back_inserter(pairs));
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
    for (const auto& [a, b] : pairs)
        out.emplace_back(static_cast<std::uint32_t>(std::min(a.idx(), b.idx())),
                         static_cast<std::uint32_t>(std::max(a.idx(), b.idx())));
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

std::vector<MeshIssue> check_mesh(const TriangleMesh& m) {
    std::vector<MeshIssue> issues;
    auto at = [&](std::uint32_t t) { return m.source + ": triangle " + std::to_string(t) + ": "; };
    for (std::uint32_t e = 0; e < m.edges.size(); ++e) {
        const auto& tris = m.edge_triangles[e];
        const std::string verts = " (vertices " + std::to_string(m.edges[e][0]) + "-" +
                                  std::to_string(m.edges[e][1]) + ")";
        if (tris.size() == 1)
            issues.push_back({MeshIssue::open_edge, tris[0], at(tris[0]) + "open edge" + verts});
        else if (tris.size() > 2)
            issues.push_back({MeshIssue::non_manifold_edge, tris[0],
                              at(tris[0]) + "non-manifold edge shared by " +
                                  std::to_string(tris.size()) + " triangles" + verts});
        else {
            // Consistent orientation: the two triangles run along the edge in opposite directions.
            auto runs_forward = [&](std::uint32_t t) {
                for (int k = 0; k < 3; ++k)
                    if (m.triangle_edges[t][static_cast<std::size_t>(k)] == e)
                        return m.triangles[t][static_cast<std::size_t>(k)] == m.edges[e][0];
                return false;
            };
            if (runs_forward(tris[0]) == runs_forward(tris[1]))
                issues.push_back({MeshIssue::inconsistent_orientation, tris[1],
                                  at(tris[1]) + "orientation opposite to triangle " +
                                      std::to_string(tris[0]) + verts});
        }
    }
    for (const auto& [a, b] : self_intersections(m))
        issues.push_back(
            {MeshIssue::self_intersection, a, at(a) + "intersects triangle " + std::to_string(b)});
    return issues;
}

}  // namespace sinterdem
