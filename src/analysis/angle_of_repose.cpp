#include "analysis/angle_of_repose.hpp"

#include <cmath>
#include <numbers>

#include "core/particles.hpp"

namespace sinterdem {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

// Least-squares slope of h against rho; nan when fewer than three points.
double fitted_slope(const std::vector<double>& rho, const std::vector<double>& h) {
    const std::size_t n = rho.size();
    if (n < 3) return std::nan("");
    double sr = 0, sh = 0;
    for (std::size_t k = 0; k < n; ++k) {
        sr += rho[k];
        sh += h[k];
    }
    const double mr = sr / static_cast<double>(n), mh = sh / static_cast<double>(n);
    double num = 0, den = 0;
    for (std::size_t k = 0; k < n; ++k) {
        num += (rho[k] - mr) * (h[k] - mh);
        den += (rho[k] - mr) * (rho[k] - mr);
    }
    return den > 0 ? num / den : std::nan("");
}

// The angle of the flank seen from the side, on the phi side of the axis: every
// heap particle is projected on the vertical plane through the axis along phi
// (a camera looking across that plane sees this outline), and the outline is
// the highest top z + r at each distance s from the axis.
double direction_angle(const Particles& p, const std::vector<std::size_t>& heap,
                       const HeapGeometry& g, const AngleOfReposeOptions& o, double bin,
                       double phi) {
    const Vec3 e(std::cos(phi), std::sin(phi), 0);
    const int bins = static_cast<int>(std::ceil(g.rim_radius / bin));
    std::vector<double> top(static_cast<std::size_t>(bins), -1e300);
    for (std::size_t i : heap) {
        const double s = (p.x[i] - g.axis_point).dot(e);
        if (s < 0) continue;
        const int b = static_cast<int>(s / bin);
        if (b >= bins) continue;
        top[static_cast<std::size_t>(b)] =
            std::max(top[static_cast<std::size_t>(b)], p.x[i].z() + p.radius[i]);
    }
    std::vector<double> rho, h;
    for (int b = 0; b < bins; ++b) {
        const double r = (b + 0.5) * bin;
        if (top[static_cast<std::size_t>(b)] < -1e299) continue;
        if (r < o.apex_fraction * g.rim_radius || r > o.toe_fraction * g.rim_radius) continue;
        rho.push_back(r);
        h.push_back(top[static_cast<std::size_t>(b)]);
    }
    const double slope = fitted_slope(rho, h);
    return std::isnan(slope) ? slope : std::atan(-slope) / deg;
}

}  // namespace

AngleOfRepose angle_of_repose(const Particles& p, const HeapGeometry& g,
                              const AngleOfReposeOptions& o) {
    AngleOfRepose out;
    std::vector<std::size_t> heap;
    double diameter = 0, highest = g.top;
    const double height = g.max_height > 0 ? g.max_height : 2 * g.rim_radius;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 d = p.x[i] - g.axis_point;
        if (p.x[i].z() < g.top || p.x[i].z() > g.top + height || d.head<2>().norm() > g.rim_radius)
            continue;
        heap.push_back(i);
        diameter += 2 * p.radius[i];
        highest = std::max(highest, p.x[i].z() + p.radius[i]);
    }
    out.heap_particles = heap.size();
    out.apex_deg = std::atan((highest - g.top) / g.rim_radius) / deg;
    if (heap.size() < 10) return out;
    const double bin = o.bin_width > 0 ? o.bin_width : diameter / static_cast<double>(heap.size());
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int k = 0; k < o.directions; ++k) {
        const double a =
            direction_angle(p, heap, g, o, bin, 2 * std::numbers::pi * k / o.directions);
        out.by_direction_deg.push_back(a);
        if (std::isnan(a)) continue;
        sum += a;
        sum2 += a * a;
        ++n;
    }
    for (int s = 0; s < 4; ++s)
        out.sides_deg[static_cast<std::size_t>(s)] =
            direction_angle(p, heap, g, o, bin, s * 0.5 * std::numbers::pi);
    if (n < 2) return out;
    out.mean_deg = sum / n;
    out.spread_deg = std::sqrt(std::max(0.0, (sum2 - n * out.mean_deg * out.mean_deg) / (n - 1)));
    out.valid = true;
    return out;
}

}  // namespace sinterdem
