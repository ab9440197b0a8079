#pragma once
// Which triangles of a mesh lie within a distance of a point: asked for each
// particle at neighbour rebuilds (range = radius + skin), never every step.
// Three backends answer the same question: Embree's rtcPointQuery (default),
// CGAL's AABB tree, and brute force (the reference for tests).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

class CandidateSearch {
  public:
    virtual ~CandidateSearch() = default;
    // Appends the triangles whose closest point to x is nearer than `range`, in
    // increasing index order. Safe to call from several threads at once.
    virtual void query(const Vec3& x, double range, std::vector<std::uint32_t>& out) const = 0;
};

enum class SearchBackend { embree, cgal, brute_force };
SearchBackend parse_backend(const std::string& name);  // "embree", "cgal", "brute_force"

// The mesh must outlive the search.
std::unique_ptr<CandidateSearch> make_search(const TriangleMesh& mesh, SearchBackend backend);
std::unique_ptr<CandidateSearch> make_embree_search(const TriangleMesh& mesh);
std::unique_ptr<CandidateSearch> make_cgal_search(const TriangleMesh& mesh);
std::unique_ptr<CandidateSearch> make_brute_force_search(const TriangleMesh& mesh);

// Exact distance test used by every backend.
bool within(const TriangleMesh& mesh, std::uint32_t t, const Vec3& x, double range);

}  // namespace sinterdem
