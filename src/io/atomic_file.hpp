#pragma once
// Files written whole or not at all: the text goes to "<path>.tmp", is flushed,
// then renamed over <path>, so a run killed at any moment leaves either the old
// file or the new one, never a torn one.
#include <string>
#include <string_view>

namespace sinterdem {

// Throws IoError naming the path when the file cannot be written.
void write_file_atomically(const std::string& path, std::string_view bytes);

}  // namespace sinterdem
