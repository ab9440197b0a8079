#include "mesh/flat_regions.hpp"

#include <algorithm>
#include <cmath>

namespace sinterdem {
namespace {

struct Plane {
    Vec3 normal;
    double offset;
    bool valid;
};

Plane plane_of(const TriangleMesh& m, std::uint32_t t) {
    const Vec3 n = m.normal(t);  // zero for a degenerate triangle
    return {n, n.dot(m.corner(t, 0)), n != Vec3::Zero()};
}

}  // namespace

FlatRegions find_flat_regions(const TriangleMesh& m) {
    const std::size_t nt = m.triangles.size();
    FlatRegions out;
    out.region.assign(nt, FlatRegions::none);
    out.inner.assign(nt, 0);
    std::vector<Plane> plane(nt);
    for (std::uint32_t t = 0; t < nt; ++t) plane[t] = plane_of(m, t);
    const double tol = 1e-12 * std::max(m.bounding_diagonal(), 1e-300);
    auto coplanar = [&](const Plane& a, const Plane& b) {
        return a.valid && b.valid && a.normal.dot(b.normal) >= 1 - 1e-14 &&
               std::abs(a.offset - b.offset) <= tol;
    };
    // Regions grow across edges that join exactly two triangles, each coplanar
    // with the region's first triangle.
    std::uint32_t next = 0;
    std::vector<std::uint32_t> stack;
    for (std::uint32_t seed = 0; seed < nt; ++seed) {
        if (out.region[seed] != FlatRegions::none || !plane[seed].valid) continue;
        out.region[seed] = next;
        stack.assign(1, seed);
        while (!stack.empty()) {
            const std::uint32_t t = stack.back();
            stack.pop_back();
            for (const std::uint32_t e : m.triangle_edges[t]) {
                const auto& across = m.edge_triangles[e];
                if (across.size() != 2) continue;
                const std::uint32_t u = across[0] == t ? across[1] : across[0];
                if (out.region[u] == FlatRegions::none && coplanar(plane[seed], plane[u])) {
                    out.region[u] = next;
                    stack.push_back(u);
                }
            }
        }
        ++next;
    }
    // A corner is inside its region when all its triangles are in that region and
    // each of their edges at the corner joins two triangles.
    std::vector<std::uint32_t> corner_region(m.vertices.size(), FlatRegions::none);
    for (std::uint32_t v = 0; v < m.vertices.size(); ++v) {
        const auto& around = m.vertex_triangles[v];
        if (around.empty()) continue;
        const std::uint32_t g = out.region[around[0]];
        bool inside = g != FlatRegions::none;
        for (const std::uint32_t t : around) {
            inside = inside && out.region[t] == g;
            for (const std::uint32_t e : m.triangle_edges[t])
                if (m.edges[e][0] == v || m.edges[e][1] == v)
                    inside = inside && m.edge_triangles[e].size() == 2;
        }
        if (inside) corner_region[v] = g;
    }
    for (std::uint32_t t = 0; t < nt; ++t) {
        const auto& c = m.triangles[t];
        out.inner[t] = out.region[t] != FlatRegions::none && corner_region[c[0]] == out.region[t] &&
                       corner_region[c[1]] == out.region[t] && corner_region[c[2]] == out.region[t];
    }
    return out;
}

}  // namespace sinterdem
