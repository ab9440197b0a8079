#pragma once
// An index from 64-bit keys to 32-bit values: a hash table with open
// addressing (linear probing, at most half full), built once and then only
// read. It replaces a sort and a binary search per lookup where keys are
// looked up once each (the cells of a grid, the contact histories carried
// across a neighbour-list rebuild).
#include <bit>
#include <cstdint>
#include <vector>

namespace sinterdem {

class KeyIndex {
  public:
    static constexpr std::uint64_t no_key = ~std::uint64_t{0};  // not a valid key
    static constexpr std::uint32_t not_found = ~std::uint32_t{0};

    // Room for `count` distinct keys.
    explicit KeyIndex(std::size_t count) {
        const std::size_t size = std::bit_ceil(2 * count + 2);
        shift_ = 64 - std::countr_zero(size);
        mask_ = size - 1;
        key_.assign(size, no_key);
        value_.resize(size);
    }

    // Adds a key that is not in the index yet.
    void insert(std::uint64_t key, std::uint32_t value) {
        std::size_t h = home(key);
        while (key_[h] != no_key) h = (h + 1) & mask_;
        key_[h] = key;
        value_[h] = value;
    }

    // The value of a key, or not_found.
    std::uint32_t find(std::uint64_t key) const {
        for (std::size_t h = home(key);; h = (h + 1) & mask_) {
            if (key_[h] == key) return value_[h];
            if (key_[h] == no_key) return not_found;
        }
    }

  private:
    // Fibonacci hashing (the top bits of the product): keys that differ in
    // their low bits only, like the keys of cells along a row, land far apart.
    std::size_t home(std::uint64_t key) const {
        return static_cast<std::size_t>((key * 0x9e3779b97f4a7c15ULL) >> shift_);
    }
    std::vector<std::uint64_t> key_;
    std::vector<std::uint32_t> value_;
    std::size_t mask_ = 0;
    int shift_ = 63;
};

}  // namespace sinterdem
