#pragma once
// One exception type for bad input: its message is the one line the user sees.
#include <stdexcept>
#include <string>

namespace sinterdem {

class InputError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// A file that cannot be written or read for a reason outside the input (a
// full disk, a file-size limit, permissions): exit code 4.
class IoError : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

// Throws InputError(message) unless condition holds.
inline void require(bool condition, const std::string& message) {
    if (!condition) throw InputError(message);
}

}  // namespace sinterdem
