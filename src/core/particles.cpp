#include "core/particles.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "core/error.hpp"

namespace sinterdem {

std::uint32_t Particles::add(const Vec3& position, const Vec3& velocity, double r, double density,
                             double time, std::uint16_t material) {
    // Messages are built only on failure: add() runs for every inserted particle.
    if (!(std::isfinite(r) && r > 0))
        throw InputError("particle radius must be positive, got " + std::to_string(r));
    if (!(std::isfinite(density) && density > 0))
        throw InputError("particle density must be positive, got " + std::to_string(density));
    if (!position.allFinite() || !velocity.allFinite())
        throw InputError("particle position and velocity must be finite numbers");
    const double m = density * 4.0 / 3.0 * std::numbers::pi * r * r * r;
    x.push_back(position);
    v.push_back(velocity);
    omega.push_back(Vec3::Zero());
    force.push_back(Vec3::Zero());
    torque.push_back(Vec3::Zero());
    radius.push_back(r);
    inv_mass.push_back(1.0 / m);
    inv_inertia.push_back(1.0 / (0.4 * m * r * r));
    cold.id.push_back(next_id_);
    cold.material.push_back(material);
    cold.birth_time.push_back(time);
    return next_id_++;
}

namespace {
template <class T>
void apply_order(std::vector<T>& a, const std::vector<std::uint32_t>& order, std::vector<T>& tmp) {
    tmp.resize(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) tmp[k] = a[order[k]];
    a.swap(tmp);
}

template <class T>
void keep(std::vector<T>& a, const std::vector<char>& flag) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (!flag[i]) a[n++] = a[i];
    a.resize(n);
}
}  // namespace

void Particles::permute(const std::vector<std::uint32_t>& order) {
    std::vector<Vec3> t3;
    std::vector<double> t1;
    for (auto* a : {&x, &v, &omega, &force, &torque}) apply_order(*a, order, t3);
    for (auto* a : {&radius, &inv_mass, &inv_inertia, &cold.birth_time}) apply_order(*a, order, t1);
    std::vector<std::uint32_t> tid;
    apply_order(cold.id, order, tid);
    std::vector<std::uint16_t> tmat;
    apply_order(cold.material, order, tmat);
}

void Particles::remove(const std::vector<char>& flag) {
    for (auto* a : {&x, &v, &omega, &force, &torque}) keep(*a, flag);
    for (auto* a : {&radius, &inv_mass, &inv_inertia, &cold.birth_time}) keep(*a, flag);
    keep(cold.id, flag);
    keep(cold.material, flag);
}

}  // namespace sinterdem
