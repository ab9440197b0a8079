#include "mesh/inside_mesh.hpp"

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include "core/error.hpp"

namespace sinterdem {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Surface = CGAL::Surface_mesh<Kernel::Point_3>;

struct InsideMesh::Impl {
    Surface surface;
    std::unique_ptr<CGAL::Side_of_triangle_mesh<Surface, Kernel>> side;
};

InsideMesh::InsideMesh(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
    auto& s = impl_->surface;
    std::vector<Surface::Vertex_index> v;
    v.reserve(mesh.vertices.size());
    lo_ = Vec3::Constant(1e300);
    hi_ = Vec3::Constant(-1e300);
    for (const auto& p : mesh.vertices) {
        v.push_back(s.add_vertex(Kernel::Point_3(p.x(), p.y(), p.z())));
        lo_ = lo_.cwiseMin(p);
        hi_ = hi_.cwiseMax(p);
    }
    for (const auto& t : mesh.triangles)
        if (s.add_face(v[t[0]], v[t[1]], v[t[2]]) == Surface::null_face())
            throw InputError(mesh.source + ": not a manifold surface, so it bounds no solid");
    if (mesh.triangles.empty() || !CGAL::is_closed(s))
        throw InputError(mesh.source + ": the mesh is not closed, so it bounds no solid");
    // Inward normals would swap inside and outside: the enclosed volume, summed
    // from the triangles' corner order, must be positive.
    double volume = 0;
    for (const auto& t : mesh.triangles)
        volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])) / 6;
    if (!(volume > 0))
        throw InputError(mesh.source +
                         ": the mesh is inside out (its normals point inward, volume " +
                         std::to_string(volume) + " m^3); flip its triangles");
    impl_->side = std::make_unique<CGAL::Side_of_triangle_mesh<Surface, Kernel>>(s);
}

InsideMesh::~InsideMesh() = default;
InsideMesh::InsideMesh(InsideMesh&&) noexcept = default;
InsideMesh& InsideMesh::operator=(InsideMesh&&) noexcept = default;

bool InsideMesh::contains(const Vec3& p) const {
    if ((p.array() < lo_.array()).any() || (p.array() > hi_.array()).any()) return false;
    return (*impl_->side)(Kernel::Point_3(p.x(), p.y(), p.z())) != CGAL::ON_UNBOUNDED_SIDE;
}

}  // namespace sinterdem
