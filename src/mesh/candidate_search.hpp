#pragma once
// Which triangles of a mesh lie within a distance of a point: asked for each
// particle at neighbour rebuilds (range = radius + skin), never every step.
// Three backends answer the same question: Embree's rtcPointQuery (default),
// CGAL's AABB tree, and brute force (the reference for tests).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mesh/closest_point.hpp"
#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

// A triangle within range, with its closest point to the query point (the
// exact test computes it; the caller needs it too, and a second computation
// was most of a rebuild's wall search in the pour onto the pipe).
struct SearchHit {
    std::uint32_t triangle;
    ClosestPoint closest;
};

class CandidateSearch {
  public:
    virtual ~CandidateSearch() = default;
    // Appends the triangles whose closest point to x is nearer than `range`, in
    // increasing index order, each with that closest point. Safe to call from
    // several threads at once.
    virtual void query_hits(const Vec3& x, double range, std::vector<SearchHit>& out) const = 0;
    // The same, the triangles alone.
    void query(const Vec3& x, double range, std::vector<std::uint32_t>& out) const {
        thread_local std::vector<SearchHit> hits;
        hits.clear();
        query_hits(x, range, hits);
        for (const SearchHit& h : hits) out.push_back(h.triangle);
    }
};

enum class SearchBackend { embree, cgal, brute_force };
SearchBackend parse_backend(const std::string& name);  // "embree", "cgal", "brute_force"

// The mesh must outlive the search.
std::unique_ptr<CandidateSearch> make_search(const TriangleMesh& mesh, SearchBackend backend);
std::unique_ptr<CandidateSearch> make_embree_search(const TriangleMesh& mesh);
std::unique_ptr<CandidateSearch> make_cgal_search(const TriangleMesh& mesh);
std::unique_ptr<CandidateSearch> make_brute_force_search(const TriangleMesh& mesh);

// Exact distance test used by every backend; with `closest`, the closest
// point of a triangle within range.
bool within(const TriangleMesh& mesh, std::uint32_t t, const Vec3& x, double range,
            ClosestPoint* closest = nullptr);

}  // namespace sinterdem
