#pragma once
// A triangle mesh with its topology: vertices shared by index (after welding),
// unique edges, and which triangles meet at each edge and vertex. Features are
// numbered faces first, then edges, then vertices, so one id names any of them
// (contact history is kept per feature).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace sinterdem {

struct TriangleMesh {
    std::string source;  // file it came from (for messages)
    std::vector<Vec3> vertices;
    std::vector<std::array<std::uint32_t, 3>> triangles;

    // Topology, filled by build_topology().
    std::vector<std::array<std::uint32_t, 2>> edges;           // vertex pairs, low index first
    std::vector<std::array<std::uint32_t, 3>> triangle_edges;  // edge k joins corners k and k+1
    std::vector<std::vector<std::uint32_t>> edge_triangles;
    std::vector<std::vector<std::uint32_t>> vertex_triangles;

    void build_topology();
    std::uint32_t face_feature(std::uint32_t t) const { return t; }
    std::uint32_t edge_feature(std::uint32_t e) const {
        return static_cast<std::uint32_t>(triangles.size()) + e;
    }
    std::uint32_t vertex_feature(std::uint32_t v) const {
        return static_cast<std::uint32_t>(triangles.size() + edges.size()) + v;
    }
    Vec3 corner(std::uint32_t t, int k) const {
        return vertices[triangles[t][static_cast<std::size_t>(k)]];
    }
    Vec3 normal(std::uint32_t t) const;  // unit, by the corner order
    double area(std::uint32_t t) const;
    double bounding_diagonal() const;
};

}  // namespace sinterdem
