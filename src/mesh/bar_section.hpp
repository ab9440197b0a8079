#pragma once
// Ventilation bars: a cross-section extruded along an axis into a closed,
// outward-oriented triangle mesh.
//
// The section lives in the plane (s, t) across the axis: t along `up`, s = up x
// axis (for a bar across the travel, axis +z in the seed's axes, s is
// downstream +x; for a bar along the travel, axis +x, s is -z). Built-in shapes
// are centred on their bounding box, so a bar of any shape given the same centre
// sits at the same height; a polygon is taken as given, about the axis.
//   rectangle          width (along s) x height (along t)
//   rounded_rectangle  the same with corners of `radius`
//   circle             diameter
//   ellipse            width x height (the axes)
//   wedge              an isosceles triangle of base `width` and `height` from
//                      base to apex; the apex points up, down, downstream (+s)
//                      or upstream (-s), and `width` lies across that direction
//   polygon            any simple polygon, its points [s, t] in either order
// Curved shapes take `segments` facets per full turn.
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

using Vec2 = Eigen::Vector2d;

struct BarShape {
    std::string kind = "rectangle";
    double width = 0, height = 0, radius = 0, diameter = 0;  // m
    std::string apex = "up";   // wedge: up, down, downstream, upstream
    std::vector<Vec2> points;  // polygon
    int segments = 48;         // curved shapes: facets per full turn
    double rotate_deg = 0;     // the section turned about the axis (from s towards t)
};

// The section as a counter-clockwise polygon in (s, t). Throws InputError with
// the reason (a non-positive dimension, a radius too large for the rectangle, a
// polygon that crosses itself, naming its edges) for the caller to place.
std::vector<Vec2> bar_section(const BarShape& shape);

// Area and perimeter of the exact shape (the circle, not its polygon), for
// tests and for the study's table.
double exact_section_area(const BarShape& shape);
double exact_section_perimeter(const BarShape& shape);
double polygon_area(const std::vector<Vec2>& p);  // signed: > 0 counter-clockwise

// The section swept from `from` to `to`: side walls and two triangulated caps,
// every normal outward. `up` must not be parallel to the axis.
TriangleMesh extrude_section(const std::vector<Vec2>& section, const Vec3& from, const Vec3& to,
                             const Vec3& up);

}  // namespace sinterdem
