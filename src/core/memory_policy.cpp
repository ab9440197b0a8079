#include "core/memory_policy.hpp"

#include <malloc.h>

namespace sinterdem {

bool keep_freed_memory() {
    // mallopt returns 1 on success. M_MMAP_MAX 0: every block comes from the
    // heap; M_TRIM_THRESHOLD -1: the heap's free top is never given back.
    const bool no_mappings = mallopt(M_MMAP_MAX, 0) == 1;
    const bool no_trim = mallopt(M_TRIM_THRESHOLD, -1) == 1;
    return no_mappings && no_trim;
}

}  // namespace sinterdem
