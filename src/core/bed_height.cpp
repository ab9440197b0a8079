#include "core/bed_height.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace sinterdem {

double bed_height(const Particles& p, const BedGauge& g) {
    std::vector<double> tops;
    tops.reserve(p.size());
    const double v2 = g.max_speed * g.max_speed;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (inside_box(p.x[i], g.lo, g.hi) && p.v[i].squaredNorm() <= v2 &&
            std::none_of(g.ignore.begin(), g.ignore.end(),
                         [&](const auto& box) { return inside_box(p.x[i], box[0], box[1]); }))
            tops.push_back(p.x[i].dot(g.up) + p.radius[i]);
    if (tops.empty()) return 0;
    const auto k =
        static_cast<std::size_t>(std::floor(g.quantile * static_cast<double>(tops.size() - 1)));
    std::nth_element(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(k), tops.end());
    return tops[k];
}

}  // namespace sinterdem
