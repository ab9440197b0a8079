#pragma once
// A porosity map as the `porosity` probe writes it (probe_<name>.csv): the cells
// of its last sample, by index, and the cells around ventilation bars.
#include <array>
#include <map>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace sinterdem {

using CellIndex = std::array<int, 3>;

struct PorosityMap {
    double time = 0;  // s, of the sample
    double cell = 0;  // edge, m
    Vec3 origin;      // low corner of cell (0, 0, 0), m
    std::array<int, 3> cells{};
    std::map<CellIndex, double> porosity;
};

// Throws InputError naming the file when it cannot be read or holds no sample.
PorosityMap read_porosity_map(const std::string& path);

// The cells of a map around bars (axis-aligned bounding boxes, m) that run along
// grid axis `along`, with `up` another grid axis; the third is "beside".
//   bar:    cells the bar's cross-section overlaps, within its length
//   below:  the cell under the lowest bar cell of each column
//   above:  the cell over the highest
//   beside: the cells next to the bar's cells across, in the bar's rows
//   length: every cell within the bar's length (the columns a fan draws through)
// A cell of one bar is not "below", "beside" or "above" another.
struct BarRegions {
    std::vector<CellIndex> bar, below, beside, above, length;
};
BarRegions bar_regions(const PorosityMap& map, const std::vector<std::array<Vec3, 2>>& bars,
                       int along, int up);

}  // namespace sinterdem
