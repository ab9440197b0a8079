#pragma once
// Flat regions of a triangle mesh: the connected patches of exactly coplanar
// triangles (a tessellated wall, the face of a box), and which triangles lie
// inside their patch.
//
// A triangle is inner when every triangle that shares one of its corners lies in
// its patch and every edge at those corners joins exactly two triangles: an inner
// triangle touches no edge of its patch, so a point of the patch's plane near an
// inner triangle has the patch all around it. MeshWall uses this to leave out of
// a sphere's candidates the inner triangles of a patch that the sphere cannot
// reach as a face contact before its next rebuild (mesh_wall.cpp).
#include <cstdint>
#include <vector>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

struct FlatRegions {
    static constexpr std::uint32_t none = UINT32_MAX;  // a degenerate triangle
    std::vector<std::uint32_t> region;                 // per triangle
    std::vector<char> inner;                           // per triangle
};

// Needs mesh.build_topology(). Triangles are coplanar when their unit normals
// agree to 1e-14 and their planes' offsets to 1e-12 of the mesh's size, against
// the first triangle of the region (so a region never drifts over a gently
// curved surface): only truly flat tessellations form regions wider than one
// triangle.
FlatRegions find_flat_regions(const TriangleMesh& mesh);

}  // namespace sinterdem
