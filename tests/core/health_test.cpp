// The pair guard of World::check_health: a run stops when two spheres overlap
// by more than run.max_overlap of the smaller radius, and its message names
// the deepest pair. Spheres on a line in free space, with a spring so soft
// (1e-6 N/m) that no overlap changes by a measurable amount over the check's
// 50 steps.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "../physics/test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr double radius = 0.004;  // m

// Ten spheres on the x axis, 0.5 mm apart, but for the given pairs (k, k + 1),
// which overlap by the given fraction of the radius.
World line_of_spheres(const std::vector<std::pair<int, double>>& deep) {
    World w;
    w.dt = 1e-5;
    w.skin = 0.002;
    w.gravity = Vec3::Zero();
    w.set_particle_model(law({{"voigt_normal", {{"stiffness", "1e-6"}, {"damping", "0"}}}}));
    double x = 0;
    for (int k = 0; k < 10; ++k) {
        w.particles.add(Vec3(x, 0, 0), Vec3::Zero(), radius, 2500, 0);
        double gap = 0.0005;
        for (const auto& [at, fraction] : deep)
            if (at == k) gap = -fraction * radius;
        x += 2 * radius + gap;
    }
    return w;
}

// The message of the SimulationError that `steps` steps throw, or "".
std::string error_of(World& w, std::uint64_t steps) {
    try {
        w.run(steps);
    } catch (const SimulationError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(health, a_pair_deeper_than_max_overlap_stops_the_run_naming_the_deepest) {
    // Pairs (2, 3) and (6, 7) beyond the limit of 50%, (6, 7) the deeper.
    World w = line_of_spheres({{2, 0.55}, {6, 0.7}, {4, 0.45}});
    const std::string msg = error_of(w, 200);
    ASSERT_FALSE(msg.empty()) << "no stop";
    EXPECT_NE(msg.find("step 50,"), std::string::npos) << msg;  // the first check
    EXPECT_NE(msg.find("particles id 6 and id 7 overlap by 70"), std::string::npos) << msg;
    EXPECT_NE(msg.find("run.max_overlap"), std::string::npos) << msg;
}

TEST(health, pairs_within_max_overlap_run_on) {
    World w = line_of_spheres({{2, 0.45}, {6, 0.49}});
    EXPECT_EQ(error_of(w, 200), "");
    EXPECT_EQ(w.steps, 200u);
    // The same bed with the limit below its deepest pair stops.
    World strict = line_of_spheres({{2, 0.45}, {6, 0.49}});
    strict.max_overlap = 0.48;
    EXPECT_NE(error_of(strict, 200).find("particles id 6 and id 7 overlap by 49"),
              std::string::npos);
}
