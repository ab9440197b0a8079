#include "mesh/mesh_writer.hpp"

#include <cstdint>
#include <cstring>
#include <sstream>

#include "io/atomic_file.hpp"

namespace sinterdem {

void write_mesh(const TriangleMesh& m, const std::string& path, MeshFormat format) {
    std::ostringstream out;
    out.precision(17);
    switch (format) {
        case MeshFormat::stl_ascii:
            out << "solid sinterdem\n";
            for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
                const Vec3 n = m.normal(t);
                out << "facet normal " << n.x() << " " << n.y() << " " << n.z()
                    << "\n  outer loop\n";
                for (int k = 0; k < 3; ++k) {
                    const Vec3 p = m.corner(t, k);
                    out << "    vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
                }
                out << "  endloop\nendfacet\n";
            }
            out << "endsolid sinterdem\n";
            break;
        case MeshFormat::stl_binary: {
            std::string bytes(80, ' ');
            bytes.replace(0, 16, "sinterdem binary");
            const auto n = static_cast<std::uint32_t>(m.triangles.size());
            bytes.append(reinterpret_cast<const char*>(&n), 4);
            for (std::uint32_t t = 0; t < n; ++t) {
                float f[12];
                const Vec3 nn = m.normal(t);
                for (int a = 0; a < 3; ++a) f[a] = static_cast<float>(nn[a]);
                for (int k = 0; k < 3; ++k)
                    for (int a = 0; a < 3; ++a)
                        f[3 + 3 * k + a] = static_cast<float>(m.corner(t, k)[a]);
                bytes.append(reinterpret_cast<const char*>(f), sizeof f);
                bytes.append(2, '\0');
            }
            write_file_atomically(path, bytes);
            return;
        }
        case MeshFormat::obj:
            for (const auto& v : m.vertices)
                out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
            for (const auto& t : m.triangles)
                out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
            break;
        case MeshFormat::ply:
            out << "ply\nformat ascii 1.0\nelement vertex " << m.vertices.size()
                << "\nproperty double x\nproperty double y\nproperty double z\nelement face "
                << m.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
            for (const auto& v : m.vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
            for (const auto& t : m.triangles)
                out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
            break;
    }
    write_file_atomically(path, out.str());
}

}  // namespace sinterdem
