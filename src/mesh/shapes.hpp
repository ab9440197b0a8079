#pragma once
// Generated meshes of simple equipment: tessellated rectangles (regular or with
// jittered, irregular triangles), boxes, pipes and cones. Used by the geometry
// of the cases and by the mesh regression tests.
#include <cstdint>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

// The rectangle [x0, x1] x [y0, y1] at height z, normal +z, split into nx by ny
// cells of two triangles. jitter (0 to 0.4) moves inner vertices by that fraction
// of a cell and picks each cell's diagonal at random, so the triangles are irregular.
TriangleMesh rectangle_mesh(double x0, double x1, double y0, double y1, double z, int nx, int ny,
                            double jitter = 0, std::uint64_t seed = 1);

// The parallelogram origin + s u + t v (s, t in [0, 1]) split into nu by nv cells.
TriangleMesh parallelogram_mesh(const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv);

// A flat disk about z at height z (normal +z), `segments` triangles in a fan.
TriangleMesh disk_mesh(const Vec3& centre, double radius, int segments);

// Reverses every triangle's corner order (and so its normal).
void flip_orientation(TriangleMesh& m);

// Appends b's triangles to a (vertices are not shared: weld with clean_mesh()).
void append_mesh(TriangleMesh& a, const TriangleMesh& b);

// The faces of the box [lo, hi], each split n x n, normals inward; no lid when open_top.
TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi, int n, bool open_top);

// A pipe along z from z0 to z1 of the given radius: `segments` facets around,
// `rings` along; normals point away from the axis (as for the cone).
TriangleMesh pipe_mesh(double radius, double z0, double z1, int segments, int rings);

// A cone (hopper wall) about z: radius r0 at z0 to r1 at z1, `segments` facets around.
TriangleMesh cone_mesh(double r0, double z0, double r1, double z1, int segments);

}  // namespace sinterdem
