#pragma once
// Loading equipment meshes with assimp (STL ascii and binary, OBJ, PLY, and what
// else assimp reads), in the case's units and transform, then cleaned: vertices
// within a tolerance tied to the mesh's size are welded (CAD triangle soups
// repeat every shared vertex with round-off), degenerate and duplicate triangles
// are dropped, and the mesh is checked (mesh_check.hpp).
#include <string>
#include <vector>

#include "mesh/mesh_check.hpp"
#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

struct MeshTransform {
    double scale = 1.0;                // file units to metres (e.g. 1e-3 for "mm")
    Vec3 rotation_deg = Vec3::Zero();  // about x, then y, then z, degrees
    Vec3 translation = Vec3::Zero();   // m, applied last
    Vec3 apply(const Vec3& p) const;
};

struct LoadReport {
    std::size_t file_triangles = 0;
    std::size_t welded_vertices = 0;  // vertices merged into others
    double weld_tolerance = 0;        // m
    std::vector<MeshIssue> issues;    // warnings (errors throw)
};

// Scale factor of a length unit name ("m", "mm", "cm", "in"...). Throws InputError.
double unit_scale(const std::string& units, const std::string& what);

// Throws InputError naming the file (and the triangle) for a missing or unreadable
// file, no triangles, non-finite coordinates, or only degenerate triangles.
TriangleMesh load_mesh(const std::string& path, const MeshTransform& transform,
                       LoadReport* report = nullptr);

// Welds vertices closer than `tolerance`, drops degenerate and duplicate triangles
// (recorded in `report`), builds the topology and checks it.
void clean_mesh(TriangleMesh& mesh, double tolerance, LoadReport& report);

}  // namespace sinterdem
