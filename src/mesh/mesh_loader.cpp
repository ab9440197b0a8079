#include "mesh/mesh_loader.hpp"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <unordered_map>

#include "core/error.hpp"
#include "io/input_file.hpp"
#include "mesh/ply_check.hpp"

namespace sinterdem {

Vec3 MeshTransform::apply(const Vec3& p) const {
    const Vec3 a = rotation_deg * (std::numbers::pi / 180.0);
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(a.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(a.y(), Vec3::UnitY()) *
         Eigen::AngleAxisd(a.x(), Vec3::UnitX()))
            .toRotationMatrix();
    return r * (scale * p) + translation;
}

double unit_scale(const std::string& units, const std::string& what) {
    static const std::map<std::string, double> table = {{"m", 1.0},    {"mm", 1e-3}, {"cm", 1e-2},
                                                        {"dm", 0.1},   {"um", 1e-6}, {"in", 0.0254},
                                                        {"ft", 0.3048}};
    auto it = table.find(units);
    if (it == table.end())
        throw InputError(what + ": unknown length unit \"" + units +
                         "\" (m, mm, cm, dm, um, in, ft)");
    return it->second;
}

namespace {

void collect(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, TriangleMesh& out,
             const MeshTransform& transform) {
    const aiMatrix4x4 m = parent * node->mTransformation;
    for (unsigned k = 0; k < node->mNumMeshes; ++k) {
        const aiMesh* mesh = scene->mMeshes[node->mMeshes[k]];
        const auto base = static_cast<std::uint32_t>(out.vertices.size());
        for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            const aiVector3D p = m * mesh->mVertices[v];
            out.vertices.push_back(transform.apply(Vec3(p.x, p.y, p.z)));
        }
        for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) continue;  // points and lines left by triangulation
            // Whatever the format and its reader, no index is used unchecked (a
            // negative one arrives as a large unsigned).
            for (unsigned c = 0; c < 3; ++c)
                if (face.mIndices[c] >= mesh->mNumVertices)
                    throw InputError(out.source + ": face " + std::to_string(f) +
                                     " names vertex index " +
                                     std::to_string(static_cast<std::int32_t>(face.mIndices[c])) +
                                     ", past the " + std::to_string(mesh->mNumVertices) +
                                     " vertices of its mesh");
            out.triangles.push_back(
                {base + face.mIndices[0], base + face.mIndices[1], base + face.mIndices[2]});
        }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c)
        collect(scene, node->mChildren[c], m, out, transform);
}

// assimp's OFF reader copies the vertices a face names without checking the
// index (it reads past its array): the faces of an OFF file are checked here,
// line by line, before assimp reads it.
void check_off_indices(const std::string& path) {
    std::ifstream in(path);
    std::string line;
    std::size_t line_no = 0;
    auto next_line = [&](std::istringstream& fields) {
        while (std::getline(in, line)) {
            ++line_no;
            const auto hash = line.find('#');
            if (hash != std::string::npos) line.erase(hash);
            if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
            fields = std::istringstream(line);
            return true;
        }
        return false;
    };
    std::istringstream fields;
    if (!next_line(fields)) return;
    std::string keyword;
    fields >> keyword;
    if (keyword.size() < 3 || keyword.substr(keyword.size() - 3) != "OFF")
        return;  // assimp decides
    long long vertices = -1, faces = -1;
    if (!(fields >> vertices)) {
        if (!next_line(fields)) return;
        fields >> vertices;
    }
    fields >> faces;
    if (vertices < 0 || faces < 0) return;  // assimp refuses what has no counts
    for (long long v = 0; v < vertices; ++v)
        if (!next_line(fields)) return;
    for (long long f = 0; f < faces && next_line(fields); ++f) {
        long long corners = 0;
        fields >> corners;
        for (long long c = 0; c < corners; ++c) {
            long long index = 0;
            if (!(fields >> index)) break;
            if (index < 0 || index >= vertices)
                throw InputError(path + ":" + std::to_string(line_no) + ": face " +
                                 std::to_string(f) + " names vertex index " +
                                 std::to_string(index) + ", past the " + std::to_string(vertices) +
                                 " vertices of the file");
        }
    }
}

// assimp reads an ASCII STL cut short as the triangles it got to: one without
// its closing "endsolid" is refused. (A binary STL, which may also start with
// "solid", is told by its size: 84 bytes and 50 per triangle.)
void check_stl_complete(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() >= 84) {
        std::uint32_t n = 0;
        std::memcpy(&n, bytes.data() + 80, sizeof n);
        if (bytes.size() == 84 + 50 * static_cast<std::uint64_t>(n)) return;  // binary
    }
    const auto first = bytes.find_first_not_of(" \t\r\n");
    if (first == std::string::npos || bytes.compare(first, 5, "solid") != 0)
        return;  // assimp decides
    const auto last = bytes.find_last_not_of(" \t\r\n\0");
    const std::string tail = bytes.substr(last > 300 ? last - 300 : 0);
    if (tail.find("endsolid") == std::string::npos)
        throw InputError(path +
                         ": an ASCII STL without its closing \"endsolid\": the file is cut short");
}

}  // namespace

void clean_mesh(TriangleMesh& mesh, double tolerance, LoadReport& report) {
    // Weld: hash vertices on a grid of the tolerance; a vertex joins the first
    // earlier vertex within the tolerance in its own or a neighbouring cell.
    std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid;
    std::vector<std::uint32_t> remap(mesh.vertices.size());
    std::vector<Vec3> kept;
    const double cell = tolerance > 0 ? tolerance : 1.0;
    // The weld grid counts cells in 64-bit integers, and a mesh far from the
    // origin for its size has lost its precision anyway (found by fuzzing).
    double far = 0;
    for (const auto& p : mesh.vertices) far = std::max(far, p.cwiseAbs().maxCoeff());
    if (!(far / cell < 1e15)) {
        char where[64];
        std::snprintf(where, sizeof where, "%.3g m", far);
        throw InputError(mesh.source + ": a vertex lies " + where +
                         " from the origin, too far for a mesh of this size (are the units "
                         "right?)");
    }
    auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
        return (x & 0x1fffff) | (y & 0x1fffff) << 21 | (z & 0x1fffff) << 42;
    };
    for (std::uint32_t v = 0; v < mesh.vertices.size(); ++v) {
        const Vec3& p = mesh.vertices[v];
        const auto c = (p / cell).array().floor().cast<std::int64_t>();
        std::uint32_t found = static_cast<std::uint32_t>(-1);
        for (std::int64_t dz = -1; dz <= 1 && found == static_cast<std::uint32_t>(-1); ++dz)
            for (std::int64_t dy = -1; dy <= 1 && found == static_cast<std::uint32_t>(-1); ++dy)
                for (std::int64_t dx = -1; dx <= 1 && found == static_cast<std::uint32_t>(-1);
                     ++dx) {
                    auto it = grid.find(key(c[0] + dx, c[1] + dy, c[2] + dz));
                    if (it == grid.end()) continue;
                    for (auto k : it->second)
                        if ((kept[k] - p).norm() <= tolerance) {
                            found = k;
                            break;
                        }
                }
        if (found == static_cast<std::uint32_t>(-1)) {
            found = static_cast<std::uint32_t>(kept.size());
            kept.push_back(p);
            grid[key(c[0], c[1], c[2])].push_back(found);
        }
        remap[v] = found;
    }
    report.welded_vertices += mesh.vertices.size() - kept.size();
    mesh.vertices.swap(kept);

    // Drop degenerate (collapsed or zero-area) and duplicate triangles.
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::set<std::array<std::uint32_t, 3>> seen;
    const double min_area = 1e-12 * std::pow(mesh.bounding_diagonal(), 2);
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t) {
        std::array<std::uint32_t, 3> tri{remap[mesh.triangles[t][0]], remap[mesh.triangles[t][1]],
                                         remap[mesh.triangles[t][2]]};
        const Vec3 a = mesh.vertices[tri[0]], b = mesh.vertices[tri[1]], c = mesh.vertices[tri[2]];
        const std::string where = mesh.source + ": triangle " + std::to_string(t) + ": ";
        if (tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] ||
            0.5 * (b - a).cross(c - a).norm() <= min_area) {
            report.issues.push_back(
                {MeshIssue::degenerate, t, where + "degenerate (zero area), dropped"});
            continue;
        }
        auto sorted = tri;
        std::sort(sorted.begin(), sorted.end());
        if (!seen.insert(sorted).second) {
            report.issues.push_back(
                {MeshIssue::duplicate, t, where + "duplicate of an earlier triangle, dropped"});
            continue;
        }
        tris.push_back(tri);
    }
    if (tris.empty())
        throw InputError(mesh.source + ": all " + std::to_string(mesh.triangles.size()) +
                         " triangles are degenerate");
    mesh.triangles.swap(tris);
    mesh.build_topology();
    auto more = check_mesh(mesh);
    report.issues.insert(report.issues.end(), more.begin(), more.end());
}

TriangleMesh load_mesh(const std::string& path, const MeshTransform& transform,
                       LoadReport* report) {
    if (!std::filesystem::exists(path)) throw InputError(path + ": mesh file not found");
    check_input_file(path, "the mesh file", std::uintmax_t{4} << 30);
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char ch) { return std::tolower(ch); });
    if (ext == ".off") check_off_indices(path);
    if (ext == ".stl") check_stl_complete(path);
    if (ext == ".ply") check_ply_file(path);
    Assimp::Importer importer;
    // No vertex joining here: welding with a tolerance is done below.
    // Validated first, then checked for faces without corners (assimp's
    // triangulation aborts the process on one), then triangulated.
    const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure);
    auto refuse_unread = [&] {
        const std::string why = importer.GetErrorString();
        throw InputError(path + ": cannot read the mesh (" + why + ")" +
                         (why.find("mIndices") != std::string::npos
                              ? ": a face names a vertex index past the vertices of its mesh"
                              : ""));
    };
    if (!scene || !scene->mRootNode) refuse_unread();
    for (unsigned m = 0; m < scene->mNumMeshes; ++m)
        for (unsigned f = 0; f < scene->mMeshes[m]->mNumFaces; ++f)
            if (scene->mMeshes[m]->mFaces[f].mNumIndices == 0)
                throw InputError(path + ": face " + std::to_string(f) + " has no corners");
    scene = importer.ApplyPostProcessing(aiProcess_Triangulate);
    if (!scene || !scene->mRootNode) refuse_unread();
    TriangleMesh mesh;
    mesh.source = path;
    collect(scene, scene->mRootNode, aiMatrix4x4(), mesh, transform);
    if (mesh.triangles.empty()) throw InputError(path + ": the mesh has no triangles");
    for (std::uint32_t t = 0; t < mesh.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k)
            if (!mesh.corner(t, k).allFinite())
                throw InputError(path + ": triangle " + std::to_string(t) +
                                 " has a coordinate that is not a finite number");
    // A vertex no triangle uses is welded all the same (found by fuzzing).
    for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
        if (!mesh.vertices[v].allFinite())
            throw InputError(path + ": vertex " + std::to_string(v) +
                             " has a coordinate that is not a finite number");
    LoadReport local;
    LoadReport& r = report ? *report : local;
    r.file_triangles = mesh.triangles.size();
    // CAD round-off is relative to the size of the part: 1e-7 of its diagonal.
    r.weld_tolerance = 1e-7 * mesh.bounding_diagonal();
    clean_mesh(mesh, r.weld_tolerance, r);
    return mesh;
}

}  // namespace sinterdem
