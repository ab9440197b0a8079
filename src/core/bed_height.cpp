#include "core/bed_height.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sinterdem {

double bed_height(const Particles& p, double quantile) {
    if (p.size() == 0) return 0;
    std::vector<double> tops(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) tops[i] = p.x[i].z() + p.radius[i];
    const auto k =
        static_cast<std::size_t>(std::floor(quantile * static_cast<double>(p.size() - 1)));
    std::nth_element(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(k), tops.end());
    return tops[k];
}

}  // namespace sinterdem
