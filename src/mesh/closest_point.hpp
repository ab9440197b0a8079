#pragma once
// The point of a triangle closest to a point, and the Voronoi region it lies
// in: the face interior, one of the three edges, or one of the three corners.
// (The region method of Ericson, Real-Time Collision Detection, section 5.1.5.)
#include "core/vec3.hpp"

namespace sinterdem {

enum class Region { face, edge, vertex };

struct ClosestPoint {
    Vec3 point;
    Region region;
    int index;  // edge k joins corners k and k+1; vertex k is corner k; 0 for the face
};

ClosestPoint closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace sinterdem
