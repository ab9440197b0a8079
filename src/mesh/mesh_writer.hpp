#pragma once
// Writes a mesh as STL (ascii or binary), OBJ or PLY (ascii), by the file's extension.
#include <string>

#include "mesh/triangle_mesh.hpp"

namespace sinterdem {

enum class MeshFormat { stl_ascii, stl_binary, obj, ply };
// Throws IoError naming the path on failure.
void write_mesh(const TriangleMesh& mesh, const std::string& path, MeshFormat format);

}  // namespace sinterdem
