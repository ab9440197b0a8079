#include "mesh/triangle_mesh.hpp"

#include <algorithm>
#include <map>

namespace sinterdem {

void TriangleMesh::build_topology() {
    edges.clear();
    triangle_edges.assign(triangles.size(), {});
    edge_triangles.clear();
    vertex_triangles.assign(vertices.size(), {});
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> index;
    for (std::uint32_t t = 0; t < triangles.size(); ++t) {
        for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = triangles[t][static_cast<std::size_t>(k)];
            const std::uint32_t b = triangles[t][static_cast<std::size_t>((k + 1) % 3)];
            const auto key = std::minmax(a, b);
            auto [it, fresh] = index.try_emplace({key.first, key.second},
                                                 static_cast<std::uint32_t>(edges.size()));
            if (fresh) {
                edges.push_back({key.first, key.second});
                edge_triangles.emplace_back();
            }
            triangle_edges[t][static_cast<std::size_t>(k)] = it->second;
            edge_triangles[it->second].push_back(t);
            vertex_triangles[a].push_back(t);
        }
    }
}

Vec3 TriangleMesh::normal(std::uint32_t t) const {
    const Vec3 n = (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
    const double l = n.norm();
    return l > 0 ? Vec3(n / l) : Vec3::Zero();
}

double TriangleMesh::area(std::uint32_t t) const {
    return 0.5 * (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0)).norm();
}

double TriangleMesh::bounding_diagonal() const {
    if (vertices.empty()) return 0;
    Vec3 lo = vertices[0], hi = vertices[0];
    for (const auto& v : vertices) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
    }
    return (hi - lo).norm();
}

}  // namespace sinterdem
