#pragma once
// Which points lie inside a closed triangle mesh (a solid piece of equipment,
// such as a ventilation bar). CGAL's Side_of_triangle_mesh on an AABB tree;
// the mesh must be closed, else InputError names it.
#include <memory>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

class InsideMesh {
  public:
    explicit InsideMesh(const TriangleMesh& mesh);
    ~InsideMesh();
    InsideMesh(InsideMesh&&) noexcept;
    InsideMesh& operator=(InsideMesh&&) noexcept;

    bool contains(const Vec3& point) const;  // points on the surface count as inside
    Vec3 lo() const { return lo_; }          // bounding box
    Vec3 hi() const { return hi_; }

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    Vec3 lo_, hi_;
};

}  // namespace sinterdem
