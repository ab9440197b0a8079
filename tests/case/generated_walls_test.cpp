// Walls generated from case keys (a solid box, a parallelogram), walls left out
// with enabled = false, and feeds that start and stop on bed-height events.
#include <gtest/gtest.h>

#include <cstdio>

#include "../read_file.hpp"
#include "case/case.hpp"
#include "core/error.hpp"
#include "mesh/inside_mesh.hpp"
#include "mesh/mesh_wall.hpp"

using namespace sinterdem;

namespace {

const std::string pour_path = SINTERDEM_SOURCE_DIR "/cases/pour/pour.toml";

// The pour case with its mesh box replaced by `walls` (TOML) and its insertion by `feed`.
std::string pour_case(const std::string& walls, const std::string& extra = "") {
    std::string t = sinterdem::testing::read_file(pour_path);
    const auto a = t.find("[[walls]]"), b = t.find("[domain]");
    t.replace(a, b - a, walls + "\n");
    return t + extra;
}

const std::string floor_wall = R"(
[[walls]]
name = "floor"
type = "parallelogram"
origin = ["-100 mm", "-100 mm", 0]
u = ["200 mm", 0, 0]
v = [0, "200 mm", 0]
)";

const std::string floor_and_bar = floor_wall + R"(
[[walls]]
name = "bar"
type = "box"
min = ["-50 mm", "-10 mm", "40 mm"]
max = ["50 mm", "10 mm", "60 mm"]
)";

std::string error_of(const std::string& text) {
    try {
        build_simulation(parse_case(text, pour_path));
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(generated_walls, box_is_a_closed_outward_solid_and_parallelogram_a_flat_patch) {
    auto sim = build_simulation(parse_case(pour_case(floor_and_bar), pour_path));
    ASSERT_EQ(sim->world.wall_count(), 2);
    const auto& floor = dynamic_cast<const MeshWall&>(sim->world.wall(0));
    const auto& bar = dynamic_cast<const MeshWall&>(sim->world.wall(1));
    EXPECT_EQ(floor.mesh().triangles.size(), 2u);
    EXPECT_EQ(bar.mesh().triangles.size(), 12u);
    // Outward: every face normal points away from the box centre.
    const Vec3 centre(0, 0, 0.05);
    for (std::uint32_t t = 0; t < bar.mesh().triangles.size(); ++t)
        EXPECT_GT(bar.mesh().normal(t).dot(bar.mesh().corner(t, 0) - centre), 0) << t;
    // Closed: the inside test accepts it and finds its inside.
    InsideMesh inside(bar.mesh());
    EXPECT_TRUE(inside.contains(centre));
    EXPECT_TRUE(inside.contains(Vec3(0.049, 0.009, 0.041)));
    EXPECT_FALSE(inside.contains(Vec3(0.051, 0, 0.05)));
    EXPECT_FALSE(inside.contains(Vec3(0, 0, 0.061)));
    // An open patch bounds no solid.
    EXPECT_THROW(InsideMesh{floor.mesh()}, InputError);
}

TEST(generated_walls, disabled_wall_is_left_out) {
    auto text = pour_case(floor_and_bar);
    Case c = parse_case(text, pour_path, {"walls.1.enabled=false"});
    auto sim = build_simulation(c);
    ASSERT_EQ(sim->world.wall_count(), 1);
    EXPECT_EQ(sim->world.wall(0).name(), "floor");
    EXPECT_NE(error_of(pour_case(R"(
[[walls]]
name = "floor"
type = "box"
enabled = "no"
min = [0, 0, 0]
max = [1, 1, 1]
)"))
                  .find("enabled: must be true or false"),
              std::string::npos);
}

TEST(generated_walls, bad_shapes_name_the_key) {
    const auto parallel = error_of(pour_case(R"(
[[walls]]
name = "chute"
type = "parallelogram"
origin = [0, 0, 0]
u = ["100 mm", 0, 0]
v = ["50 mm", 0, 0]
)"));
    EXPECT_NE(parallel.find("walls[0].v"), std::string::npos) << parallel;
    EXPECT_NE(parallel.find("span a parallelogram"), std::string::npos) << parallel;
    const auto flat = error_of(pour_case(R"(
[[walls]]
name = "bar"
type = "box"
min = [0, 0, 0]
max = ["10 mm", 0, "10 mm"]
)"));
    EXPECT_NE(flat.find("walls[0]"), std::string::npos) << flat;
    EXPECT_NE(flat.find("max"), std::string::npos) << flat;
}

TEST(generated_walls, feed_stops_and_another_starts_when_the_bed_is_high_enough) {
    // A fast fill that stops once the bed (tops along -gravity, at rest) is
    // 12 mm high; a second feed that starts then, and counts its rate from then.
    const std::string events = R"(
[[insertions]]
name = "second"
region = { min = ["-95 mm", "-95 mm", "150 mm"], max = ["95 mm", "95 mm", "250 mm"] }
sizes = [{ diameter = "8 mm" }]
material = "feed"
count = 40
rate = "200 1/s"
start_when = "bed_height >= 12 mm"
bed_gauge = { max = ["100 mm", "100 mm", "100 mm"], min = ["-100 mm", "-100 mm", 0], max_speed = "0.05 m/s" }
)";
    std::string text = pour_case(floor_wall, events);
    const auto at = text.find("count = 3000");
    text.replace(at, 12,
                 "count = 3000\nstop_when = \"bed_height >= 12 mm\"\nbed_gauge = { max_speed = "
                 "\"0.05 m/s\" }");
    auto sim = build_simulation(parse_case(text, pour_path, {"run.threads=1"}));
    World& w = sim->world;
    auto& fill = *sim->insertions[0];
    auto& second = *sim->insertions[1];
    BedGauge g;
    g.max_speed = 0.05;
    double stopped_at = -1, started_at = -1, height_at_stop = 0;
    std::uint64_t fill_at_stop = 0;
    // Until the second feed has run for 0.1 s (or 1.5 s in all).
    while (w.time < 1.5 && !(started_at > 0 && w.time > started_at + 0.1)) {
        w.step();
        if (stopped_at < 0 && fill.finished()) {
            stopped_at = w.time;
            fill_at_stop = fill.inserted();
            height_at_stop = bed_height(w.particles, g);
        }
        if (started_at < 0 && second.inserted() > 0) started_at = w.time;
    }
    std::printf("fill stopped at %.3f s after %llu spheres; second feed started at %.3f s\n",
                stopped_at, static_cast<unsigned long long>(fill_at_stop), started_at);
    ASSERT_GT(stopped_at, 0) << "the fill never stopped";
    EXPECT_LT(fill.inserted(), 3000u);
    EXPECT_EQ(fill.inserted(), fill_at_stop);  // stopped for good
    EXPECT_GE(height_at_stop, 0.0115);  // one step after the event (without walls it spreads)
    ASSERT_GT(started_at, 0) << "the second feed never started";
    EXPECT_GE(started_at, stopped_at - 0.011);  // both see the same event (5 ms checks)
    // Its 200/s runs from its start, not from t = 0: about 200 (t - start) + 1.
    const double expected = std::min(40.0, 200 * (w.time - started_at) + 1);
    EXPECT_NEAR(static_cast<double>(second.inserted()), expected, 3);
}
