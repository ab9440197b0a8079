#pragma once
// The check every input file passes before it is read: it exists and is a
// regular file (not a folder, a device such as /dev/zero, or a pipe, which
// would be read without end or block), of at most max_bytes.
#include <cstdint>
#include <string>

namespace sinterdem {

// Throws InputError naming `path` and `what` ("the case file", "the mesh file", ...).
void check_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes);

}  // namespace sinterdem
