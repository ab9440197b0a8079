#include "mesh/bar_section.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/error.hpp"

namespace sinterdem {
namespace {

constexpr double pi = std::numbers::pi;

double cross(const Vec2& a, const Vec2& b) {
    return a.x() * b.y() - a.y() * b.x();
}

// The sign of the turn a -> b -> c: > 0 counter-clockwise.
double turn(const Vec2& a, const Vec2& b, const Vec2& c) {
    return cross(b - a, c - a);
}

bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
    const double d1 = turn(c, d, a), d2 = turn(c, d, b), d3 = turn(a, b, c), d4 = turn(a, b, d);
    if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0)))
        return true;
    // Touching or collinear overlap counts as crossing: the caps could not be meshed.
    auto on = [](const Vec2& p, const Vec2& q, const Vec2& r, double t) {
        return t == 0 && std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) &&
               std::min(p.y(), q.y()) <= r.y() && r.y() <= std::max(p.y(), q.y());
    };
    return on(c, d, a, d1) || on(c, d, b, d2) || on(a, b, c, d3) || on(a, b, d, d4);
}

void require_positive(double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) {
        std::ostringstream msg;
        msg << name << " must be positive, got " << v << " m";
        throw InputError(msg.str());
    }
}

// Points on an ellipse of semi-axes a, b centred at c, from angle a0 over a span, end included.
void arc(std::vector<Vec2>& out, const Vec2& c, double a, double b, double a0, double span,
         int steps) {
    for (int k = 0; k <= steps; ++k) {
        const double phi = a0 + span * k / steps;
        out.emplace_back(c.x() + a * std::cos(phi), c.y() + b * std::sin(phi));
    }
}

std::vector<Vec2> raw_section(const BarShape& s) {
    const int n = s.segments;
    if (s.kind == "rectangle" || s.kind == "rounded_rectangle") {
        require_positive(s.width, "width");
        require_positive(s.height, "height");
        const double w = s.width / 2, h = s.height / 2;
        if (s.kind == "rectangle") return {{-w, -h}, {w, -h}, {w, h}, {-w, h}};
        require_positive(s.radius, "radius");
        if (s.radius > std::min(w, h)) {
            std::ostringstream msg;
            msg << "radius " << s.radius << " m is more than half the width or height";
            throw InputError(msg.str());
        }
        const double r = s.radius;
        const int q = std::max(1, n / 4);
        std::vector<Vec2> p;
        arc(p, {w - r, -h + r}, r, r, -pi / 2, pi / 2, q);
        arc(p, {w - r, h - r}, r, r, 0, pi / 2, q);
        arc(p, {-w + r, h - r}, r, r, pi / 2, pi / 2, q);
        arc(p, {-w + r, -h + r}, r, r, pi, pi / 2, q);
        return p;
    }
    if (s.kind == "circle" || s.kind == "ellipse") {
        double a, b;
        if (s.kind == "circle") {
            require_positive(s.diameter, "diameter");
            a = b = s.diameter / 2;
        } else {
            require_positive(s.width, "width");
            require_positive(s.height, "height");
            a = s.width / 2;
            b = s.height / 2;
        }
        std::vector<Vec2> p;
        arc(p, {0, 0}, a, b, 0, 2 * pi, n);
        p.pop_back();  // the end repeats the start
        return p;
    }
    if (s.kind == "wedge") {
        require_positive(s.width, "width");
        require_positive(s.height, "height");
        const double w = s.width / 2, h = s.height / 2;
        std::vector<Vec2> p = {{-w, -h}, {w, -h}, {0, h}};  // apex up
        double angle = 0;
        if (s.apex == "down")
            angle = pi;
        else if (s.apex == "downstream")
            angle = -pi / 2;
        else if (s.apex == "upstream")
            angle = pi / 2;
        else if (s.apex != "up")
            throw InputError("apex must be up, down, downstream or upstream, got \"" + s.apex +
                             "\"");
        const Eigen::Rotation2Dd r(angle);
        for (auto& v : p) v = r * v;
        return p;
    }
    if (s.kind == "polygon") {
        if (s.points.size() < 3)
            throw InputError("a polygon needs at least 3 points, got " +
                             std::to_string(s.points.size()));
        return s.points;
    }
    throw InputError("unknown bar shape \"" + s.kind +
                     "\" (rectangle, rounded_rectangle, circle, ellipse, wedge, polygon)");
}

void check_simple(const std::vector<Vec2>& p) {
    const std::size_t n = p.size();
    for (std::size_t k = 0; k < n; ++k)
        if ((p[k] - p[(k + 1) % n]).norm() == 0)
            throw InputError("points " + std::to_string(k) + " and " + std::to_string((k + 1) % n) +
                             " of the section coincide");
    for (std::size_t a = 0; a < n; ++a)
        for (std::size_t b = a + 2; b < n; ++b) {
            if (a == 0 && b == n - 1) continue;  // neighbours through the closing edge
            if (segments_cross(p[a], p[(a + 1) % n], p[b], p[(b + 1) % n]))
                throw InputError("the section crosses itself: edge " + std::to_string(a) + "-" +
                                 std::to_string((a + 1) % n) + " meets edge " + std::to_string(b) +
                                 "-" + std::to_string((b + 1) % n));
        }
}

// Ear clipping of a simple counter-clockwise polygon: n - 2 triangles.
std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<Vec2>& p) {
    std::vector<std::uint32_t> left(p.size());
    for (std::uint32_t k = 0; k < p.size(); ++k) left[k] = k;
    std::vector<std::array<std::uint32_t, 3>> out;
    while (left.size() > 3) {
        const std::size_t m = left.size();
        bool clipped = false;
        for (std::size_t k = 0; k < m && !clipped; ++k) {
            const std::uint32_t a = left[(k + m - 1) % m], b = left[k], c = left[(k + 1) % m];
            if (turn(p[a], p[b], p[c]) <= 0) continue;  // reflex or flat: not an ear
            bool empty = true;
            for (std::uint32_t q : left) {
                if (q == a || q == b || q == c) continue;
                if (turn(p[a], p[b], p[q]) >= 0 && turn(p[b], p[c], p[q]) >= 0 &&
                    turn(p[c], p[a], p[q]) >= 0) {
                    empty = false;
                    break;
                }
            }
            if (!empty) continue;
            out.push_back({a, b, c});
            left.erase(left.begin() + static_cast<std::ptrdiff_t>(k));
            clipped = true;
        }
        if (!clipped) throw InputError("the section cannot be triangulated (is it simple?)");
    }
    out.push_back({left[0], left[1], left[2]});
    return out;
}

}  // namespace

double polygon_area(const std::vector<Vec2>& p) {
    double a = 0;
    for (std::size_t k = 0; k < p.size(); ++k) a += cross(p[k], p[(k + 1) % p.size()]);
    return a / 2;
}

std::vector<Vec2> bar_section(const BarShape& shape) {
    if (shape.segments < 8 || shape.segments > 100000)
        throw InputError("segments must be 8 to 100000, got " + std::to_string(shape.segments));
    std::vector<Vec2> p = raw_section(shape);
    for (const auto& v : p)
        if (!v.allFinite()) throw InputError("a point of the section is not finite");
    if (shape.rotate_deg != 0) {
        const Eigen::Rotation2Dd r(shape.rotate_deg * pi / 180);
        for (auto& v : p) v = r * v;
    }
    check_simple(p);
    const double area = polygon_area(p);
    if (area == 0) throw InputError("the section has no area");
    if (area < 0) std::reverse(p.begin(), p.end());
    return p;
}

double exact_section_area(const BarShape& s) {
    if (s.kind == "rectangle") return s.width * s.height;
    if (s.kind == "rounded_rectangle") return s.width * s.height - (4 - pi) * s.radius * s.radius;
    if (s.kind == "circle") return pi * s.diameter * s.diameter / 4;
    if (s.kind == "ellipse") return pi * s.width * s.height / 4;
    if (s.kind == "wedge") return s.width * s.height / 2;
    return std::abs(polygon_area(s.points));
}

double exact_section_perimeter(const BarShape& s) {
    if (s.kind == "rectangle") return 2 * (s.width + s.height);
    if (s.kind == "rounded_rectangle")
        return 2 * (s.width + s.height) - 8 * s.radius + 2 * pi * s.radius;
    if (s.kind == "circle") return pi * s.diameter;
    if (s.kind == "ellipse") {
        // Ramanujan's second approximation: relative error below 4e-5 up to an
        // axis ratio of 10, far below what a 48-facet polygon resolves.
        const double a = s.width / 2, b = s.height / 2, h = (a - b) * (a - b) / ((a + b) * (a + b));
        return pi * (a + b) * (1 + 3 * h / (10 + std::sqrt(4 - 3 * h)));
    }
    if (s.kind == "wedge") return s.width + 2 * std::hypot(s.height, s.width / 2);
    double p = 0;
    for (std::size_t k = 0; k < s.points.size(); ++k)
        p += (s.points[k] - s.points[(k + 1) % s.points.size()]).norm();
    return p;
}

TriangleMesh extrude_section(const std::vector<Vec2>& section, const Vec3& from, const Vec3& to,
                             const Vec3& up) {
    const Vec3 axis = to - from;
    if (!(axis.norm() > 0)) throw InputError("the bar has no length (from = to)");
    const Vec3 a = axis.normalized();
    Vec3 t = up - up.dot(a) * a;
    if (!(t.norm() > 1e-9 * up.norm()))
        throw InputError("up must not be parallel to the bar's axis");
    t.normalize();
    const Vec3 s = t.cross(a);  // (s, t, a) right-handed
    TriangleMesh m;
    const auto n = static_cast<std::uint32_t>(section.size());
    for (const Vec3& end : {from, to})
        for (const Vec2& p : section) m.vertices.push_back(end + p.x() * s + p.y() * t);
    for (std::uint32_t k = 0; k < n; ++k) {
        const std::uint32_t k1 = (k + 1) % n;
        m.triangles.push_back({k, k1, n + k1});  // side, outward for a counter-clockwise section
        m.triangles.push_back({k, n + k1, n + k});
    }
    for (const auto& tri : triangulate(section)) {
        m.triangles.push_back({n + tri[0], n + tri[1], n + tri[2]});  // cap at `to`, normal +a
        m.triangles.push_back({tri[0], tri[2], tri[1]});              // cap at `from`, normal -a
    }
    m.build_topology();
    return m;
}

}  // namespace sinterdem
