// A saved state (a checkpoint's world) keeps each touching pair's history as
// its law had it; a world whose law keeps another history per pair refuses it
// with a clear error, rather than reading the values as its own. Two spheres
// pressed together in free space, no walls (whose slots' check would catch a
// law change on its own).
#include <gtest/gtest.h>

#include <string>

#include "../physics/test_world.hpp"
#include "core/error.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

World pressed_pair(const char* at_rest) {
    World w;
    w.dt = 1e-5;
    w.gravity = Vec3::Zero();
    w.set_particle_model(
        law({{"voigt_normal", {{"stiffness", "2000"}, {"damping", "0"}}},
             {"tangential_spring", {{"stiffness", "1000"}, {"friction", "0.5"}}},
             {"rolling_friction",
              {{"coefficient", "0.1"}, {"lever", "particle_radius"}, {"at_rest", at_rest}}}}));
    w.particles.add(Vec3(0, 0, 0), Vec3(0, 0.01, 0), 0.004, 2500, 0);
    w.particles.add(Vec3(0.0079, 0, 0), Vec3(0, -0.01, 0), 0.004, 2500, 0);
    return w;
}

}  // namespace

TEST(state, loads_into_the_same_law_and_is_refused_by_a_law_with_another_history) {
    World saved = pressed_pair("spring");
    saved.run(20);  // the pair touches and its springs hold history
    const std::string state = saved.save_state();

    World same = pressed_pair("spring");
    EXPECT_NO_THROW(same.load_state(state, "state.bin"));
    same.run(10);
    saved.run(10);
    EXPECT_EQ(same.particles.x[0], saved.particles.x[0]);

    World other = pressed_pair("none");  // 3 history doubles a pair, not 6
    try {
        other.load_state(state, "state.bin");
        FAIL() << "loaded";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("state.bin: its pair contact histories do not match"),
                  std::string::npos)
            << e.what();
    }
}
