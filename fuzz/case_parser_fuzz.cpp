// libFuzzer target: the case parser. Any text must either parse or raise
// InputError (a one-line message for the user); anything else (another
// exception, a crash, a sanitizer report) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "case/case.hpp"
#include "core/error.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string text(reinterpret_cast<const char*>(data), size);
    try {
        sinterdem::parse_case(text, "fuzz/case.toml", {});
    } catch (const sinterdem::InputError&) {
    }
    return 0;
}
