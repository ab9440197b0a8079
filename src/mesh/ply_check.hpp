#pragma once
// A PLY file checked before assimp reads it: assimp's PLY reader never returns
// on a header cut short, and on a body cut short it allocated without bound
// (24 GB for a 241-byte file). The header must end (end_header), and the body
// must hold every record the header declares: for ASCII, a line per record;
// for binary, each record's bytes, lists by their counts.
#include <string>

namespace sinterdem {

// Throws InputError naming the file and what is missing. A file that is not
// PLY (no "ply" first line) is left to assimp.
void check_ply_file(const std::string& path);

}  // namespace sinterdem
