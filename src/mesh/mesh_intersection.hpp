#pragma once
// Whether two triangle meshes cross: the first pair of triangles, one of each,
// that intersect (CGAL: an AABB tree of b, queried with a's triangles, exact
// predicates). Used to refuse a ventilation bar placed through a wall or the chute.
#include <cstdint>
#include <optional>
#include <utility>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

std::optional<std::pair<std::uint32_t, std::uint32_t>> first_crossing(const TriangleMesh& a,
                                                                      const TriangleMesh& b);

// The mesh shrunk about its centroid by a relative `margin`, so that surfaces
// that only touch (a bar resting on a plate, ending at a wall) do not count as crossing.
TriangleMesh shrunk(const TriangleMesh& m, double margin);

}  // namespace sinterdem
