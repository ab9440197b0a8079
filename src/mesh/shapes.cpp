#include "mesh/shapes.hpp"

#include <cmath>
#include <numbers>

#include "core/random.hpp"

namespace sinterdem {

TriangleMesh rectangle_mesh(double x0, double x1, double y0, double y1, double z, int nx, int ny,
                            double jitter, std::uint64_t seed) {
    TriangleMesh m;
    m.source = "rectangle";
    Random rnd(seed);
    const double hx = (x1 - x0) / nx, hy = (y1 - y0) / ny;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
            double x = x0 + i * hx, y = y0 + j * hy;
            if (i > 0 && i < nx) x += jitter * hx * rnd.uniform(-1, 1);
            if (j > 0 && j < ny) y += jitter * hy * rnd.uniform(-1, 1);
            m.vertices.emplace_back(x, y, z);
        }
    auto v = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const bool flip = jitter > 0 && rnd.uniform() < 0.5;
            if (!flip) {
                m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
                m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
            } else {
                m.triangles.push_back({v(i, j), v(i + 1, j), v(i, j + 1)});
                m.triangles.push_back({v(i + 1, j), v(i + 1, j + 1), v(i, j + 1)});
            }
        }
    m.build_topology();
    return m;
}

TriangleMesh parallelogram_mesh(const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv) {
    TriangleMesh m;
    m.source = "parallelogram";
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i)
            m.vertices.push_back(origin + u * (double(i) / nu) + v * (double(j) / nv));
    auto at = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nu + 1) + i); };
    for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
            m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    m.build_topology();
    return m;
}

TriangleMesh disk_mesh(const Vec3& centre, double radius, int segments) {
    TriangleMesh m;
    m.source = "disk";
    m.vertices.push_back(centre);
    for (int i = 0; i < segments; ++i) {
        const double a = 2 * std::numbers::pi * i / segments;
        m.vertices.push_back(centre + radius * Vec3(std::cos(a), std::sin(a), 0));
    }
    for (int i = 0; i < segments; ++i)
        m.triangles.push_back({0, static_cast<std::uint32_t>(1 + i),
                               static_cast<std::uint32_t>(1 + (i + 1) % segments)});
    m.build_topology();
    return m;
}

void flip_orientation(TriangleMesh& m) {
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    m.edges.clear();
}

void append_mesh(TriangleMesh& a, const TriangleMesh& b) {
    const auto base = static_cast<std::uint32_t>(a.vertices.size());
    a.vertices.insert(a.vertices.end(), b.vertices.begin(), b.vertices.end());
    for (const auto& t : b.triangles)
        a.triangles.push_back({base + t[0], base + t[1], base + t[2]});
    a.edges.clear();
}

TriangleMesh box_mesh(const Vec3& lo, const Vec3& hi, int n, bool open_top) {
    TriangleMesh m;
    m.source = "box";
    // Each face: origin corner, two edge vectors (their cross product points inward).
    struct Face {
        Vec3 o, u, v;
    };
    const Vec3 d = hi - lo;
    std::vector<Face> faces = {
        {lo, Vec3(d.x(), 0, 0), Vec3(0, d.y(), 0)},                            // floor, +z
        {Vec3(lo.x(), lo.y(), lo.z()), Vec3(0, 0, d.z()), Vec3(d.x(), 0, 0)},  // y = lo, +y
        {Vec3(lo.x(), hi.y(), lo.z()), Vec3(d.x(), 0, 0), Vec3(0, 0, d.z())},  // y = hi, -y
        {Vec3(lo.x(), lo.y(), lo.z()), Vec3(0, d.y(), 0), Vec3(0, 0, d.z())},  // x = lo, +x
        {Vec3(hi.x(), lo.y(), lo.z()), Vec3(0, 0, d.z()), Vec3(0, d.y(), 0)},  // x = hi, -x
    };
    if (!open_top)
        faces.push_back({Vec3(lo.x(), lo.y(), hi.z()), Vec3(0, d.y(), 0), Vec3(d.x(), 0, 0)});
    for (const auto& f : faces) {
        const auto base = static_cast<std::uint32_t>(m.vertices.size());
        for (int j = 0; j <= n; ++j)
            for (int i = 0; i <= n; ++i)
                m.vertices.push_back(f.o + f.u * (double(i) / n) + f.v * (double(j) / n));
        auto v = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n + 1) + i); };
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
                m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
            }
    }
    return m;  // faces repeat the box's edge vertices: weld with clean_mesh()
}

namespace {
TriangleMesh surface_of_revolution(double r0, double z0, double r1, double z1, int segments,
                                   int rings) {
    TriangleMesh m;
    m.source = "surface of revolution";
    for (int j = 0; j <= rings; ++j)
        for (int i = 0; i < segments; ++i) {
            const double a = 2 * std::numbers::pi * i / segments, s = double(j) / rings;
            const double r = r0 + (r1 - r0) * s;
            m.vertices.emplace_back(r * std::cos(a), r * std::sin(a), z0 + (z1 - z0) * s);
        }
    auto v = [&](int i, int j) {
        return static_cast<std::uint32_t>(j * segments + (i % segments));
    };
    for (int j = 0; j < rings; ++j)
        for (int i = 0; i < segments; ++i) {
            // Normals point away from the axis.
            m.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
            m.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
        }
    m.build_topology();
    return m;
}
}  // namespace

TriangleMesh pipe_mesh(double radius, double z0, double z1, int segments, int rings) {
    return surface_of_revolution(radius, z0, radius, z1, segments, rings);
}

TriangleMesh cone_mesh(double r0, double z0, double r1, double z1, int segments) {
    return surface_of_revolution(r0, z0, r1, z1, segments, 1);
}

}  // namespace sinterdem
