#pragma once
// The occupied cells of a grid, found by their Morton key, over the runs of a
// sorted key array. Only occupied cells take memory, so a grid may span a
// domain of any size with cells as small as the interaction range (a dense
// array of cells has to coarsen them when the particles spread over a wide
// floor, and each particle then tests hundreds of candidates).
#include <cstdint>
#include <vector>

#include "core/key_index.hpp"

namespace sinterdem {

class CellTable {
  public:
    struct Run {
        std::uint32_t begin = 0, end = 0;
    };

    // keys[s] is the cell key of the s-th entry of a list sorted by key; the
    // entries of one cell are then the run [begin, end) of equal keys.
    explicit CellTable(const std::vector<std::uint64_t>& keys) : index_(count_runs(keys)) {
        for (std::size_t s = 0; s < keys.size();) {
            std::size_t e = s;
            while (e < keys.size() && keys[e] == keys[s]) ++e;
            index_.insert(keys[s], static_cast<std::uint32_t>(runs_.size()));
            runs_.push_back({static_cast<std::uint32_t>(s), static_cast<std::uint32_t>(e)});
            s = e;
        }
    }

    // The entries of the cell with this key (empty when the cell is not occupied).
    Run find(std::uint64_t key) const {
        const std::uint32_t k = index_.find(key);
        return k == KeyIndex::not_found ? Run{} : runs_[k];
    }

  private:
    static std::size_t count_runs(const std::vector<std::uint64_t>& keys) {
        std::size_t runs = 0;
        for (std::size_t s = 0; s < keys.size(); ++s) runs += s == 0 || keys[s] != keys[s - 1];
        return runs;
    }
    KeyIndex index_;
    std::vector<Run> runs_;
};

}  // namespace sinterdem
