#pragma once
// Checks of a welded mesh, each named by its triangle and the file:
//   degenerate triangle       warning, dropped (zero area)
//   duplicate triangle        warning, dropped (same three vertices)
//   open edge                 warning (a chute or pallet is an open sheet)
//   non-manifold edge         warning (three or more triangles on one edge)
//   inconsistent orientation  warning (contact is two-sided and needs none; solid
//                             bodies such as bars are checked again where volume matters)
//   self-intersection         warning (CGAL); contact still works triangle by triangle
// Errors (InputError) are what makes a mesh unusable: no triangles, non-finite
// coordinates, all triangles degenerate, a missing or unreadable file.
#include <cstdint>
#include <string>
#include <vector>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

struct MeshIssue {
    enum Kind {
        degenerate,
        duplicate,
        open_edge,
        non_manifold_edge,
        inconsistent_orientation,
        self_intersection
    };
    Kind kind;
    std::uint32_t triangle;  // index in the file's order after cleaning
    std::string message;     // "chute.stl: triangle 12: open edge (vertices 3-7)"
};

const char* to_string(MeshIssue::Kind k);

// Topological checks (open, non-manifold, orientation) and CGAL's self-intersection test.
std::vector<MeshIssue> check_mesh(const TriangleMesh& mesh);

// Count of issues of one kind.
std::size_t count(const std::vector<MeshIssue>& issues, MeshIssue::Kind k);

}  // namespace sinterdem
