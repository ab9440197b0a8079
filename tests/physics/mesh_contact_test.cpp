// Mesh regression tests: a sphere on a plane of many irregular triangles must
// move exactly as on the analytic plane (compare DEM-Engine issue 73, where a
// tessellated floor doubled contacts); shared edges and vertices give one
// contact; convex edges and concave corners give the forces of the true
// geometry; a tessellated pipe converges to the cylinder; conveyors and moving
// meshes carry what they touch. The plane and the mesh compute the same point
// and normal by different arithmetic, so "exactly" is to 1e-9 relative.
#include <gtest/gtest.h>

#include <algorithm>
#include <numbers>
#include <random>

#include "mesh/closest_point.hpp"
#include "mesh/mesh_loader.hpp"
#include "mesh/mesh_wall.hpp"
#include "mesh/shapes.hpp"
#include "test_world.hpp"

using namespace sinterdem;
using namespace sinterdem::testing;

namespace {

constexpr double r = 0.004, rho = 2500, kn = 2e4, g = 9.81;

std::shared_ptr<const ContactLaw> full_law(double mu_r = 0.1,
                                           const char* lever = "particle_radius") {
    return law(
        {{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.5"}}},
         {"tangential_spring", {{"stiffness", "1e4"}, {"damping", "0.05"}, {"friction", "0.4"}}},
         {"rolling_friction", {{"coefficient", num(mu_r)}, {"lever", lever}}}});
}

// The same world twice: over the analytic plane z = 0, and over an irregular
// tessellation of it (triangles of about 5 mm, smaller than the sphere).
std::pair<World, World> plane_and_mesh(std::shared_ptr<const ContactLaw> l) {
    World plane = floor_world(l, 2e-5);
    World mesh;
    mesh.dt = 2e-5;
    mesh.set_particle_model(l);
    mesh.add_wall(std::make_unique<MeshWall>(
        "floor", rectangle_mesh(-0.2, 0.2, -0.1, 0.1, 0, 80, 40, 0.35, 9)));
    return {std::move(plane), std::move(mesh)};
}

void add_sphere(World& w, const Vec3& x, const Vec3& v, const Vec3& omega) {
    w.particles.add(x, v, r, rho, 0);
    w.particles.omega.back() = omega;
}

// Runs both for n steps, checking one wall contact whenever the plane has one.
void run_both(World& plane, World& mesh, int n) {
    for (int s = 0; s < n; ++s) {
        plane.step();
        mesh.step();
        ASSERT_EQ(mesh.wall_contacts(), plane.wall_contacts()) << "step " << s;
    }
}

double rel(const Vec3& a, const Vec3& b) {
    return (a - b).norm() / std::max(1e-12, b.norm());
}

// A place near the 100 mm box of the tests below: on each axis near one of its
// two walls (within 1.5 r, inside or out) or anywhere across it, so that faces,
// edges, corners, inside and outside are all met.
Vec3 place_near_box(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> near(-1.5 * r, 1.5 * r), across(0, 0.1), u(0, 1);
    Vec3 x;
    for (int a = 0; a < 3; ++a) {
        const double pick = u(rng);
        x[a] = pick < 0.3 ? near(rng) : pick < 0.6 ? 0.1 + near(rng) : across(rng);
    }
    return x;
}

}  // namespace

TEST(sphere_on_tessellated_plane, bounces_like_the_analytic_plane) {
    auto [plane, mesh] = plane_and_mesh(full_law());
    for (World* w : {&plane, &mesh})
        add_sphere(*w, Vec3(0.013, 0.007, 0.01), Vec3(0.2, 0.1, -1), Vec3::Zero());
    run_both(plane, mesh, 3000);
    EXPECT_LT(rel(mesh.particles.v[0], plane.particles.v[0]), 1e-9);
    EXPECT_LT(rel(mesh.particles.x[0], plane.particles.x[0]), 1e-9);
}

TEST(sphere_on_tessellated_plane, slides_and_rolls_like_the_analytic_plane) {
    auto [plane, mesh] = plane_and_mesh(full_law(0.1));
    const double z0 = r - sphere_mass(r, rho) * g / kn;
    for (World* w : {&plane, &mesh})
        add_sphere(*w, Vec3(-0.1, 0.003, z0), Vec3(0.5, 0.05, 0), Vec3::Zero());
    run_both(plane, mesh, 40000);  // slides, rolls, stops after ~0.1 m
    EXPECT_LT(plane.particles.v[0].norm(), 1e-3);
    EXPECT_LT(rel(mesh.particles.x[0], plane.particles.x[0]), 1e-9);
    EXPECT_LT((mesh.particles.omega[0] - plane.particles.omega[0]).norm(), 1e-6);
}

TEST(sphere_on_tessellated_plane, force_is_continuous_across_edges_and_vertices) {
    // Rolling freely at 0.3 m/s over 5 mm triangles crosses dozens of edges and
    // vertices; the wall force must equal the plane's at every step.
    auto [plane, mesh] = plane_and_mesh(full_law(0.0));
    const double z0 = r - sphere_mass(r, rho) * g / kn;
    for (World* w : {&plane, &mesh})
        add_sphere(*w, Vec3(-0.1, 0.01, z0), Vec3(0.3, 0.05, 0), Vec3(-0.05 / r, 0.3 / r, 0));
    double worst = 0;
    for (int s = 0; s < 20000; ++s) {
        plane.step();
        mesh.step();
        ASSERT_EQ(mesh.wall_contacts(), 1u) << "step " << s;
        worst = std::max(
            worst, (mesh.wall_force(0) - plane.wall_force(0)).norm() / plane.wall_force(0).norm());
    }
    EXPECT_GT(mesh.particles.x[0].x(), 0.0);  // it did travel 10 cm
    EXPECT_LT(worst, 1e-9);
}

TEST(mesh_edges, convex_edge_and_concave_corner_give_the_true_geometry) {
    TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.1), 3, true);
    LoadReport rep;
    clean_mesh(box, 1e-9, rep);
    auto l = law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "1"}}}});
    // Concave corner inside the box: overlaps 1e-4 with the floor and 2e-4 with the x = 0 wall.
    World corner;
    corner.gravity = Vec3::Zero();
    corner.set_particle_model(l);
    corner.add_wall(std::make_unique<MeshWall>("box", box));
    // The forces are those at the position after the step (it moved by ~1e-7 m).
    add_sphere(corner, Vec3(r - 2e-4, 0.05, r - 1e-4), Vec3::Zero(), Vec3::Zero());
    corner.step();
    const Vec3 xc = corner.particles.x[0];
    EXPECT_EQ(corner.wall_contacts(), 2u);
    EXPECT_LT(rel(corner.wall_force(0), Vec3(kn * (r - xc.x()), 0, kn * (r - xc.z()))), 1e-9);

    // Convex edge: the outside of the x = 0 wall's top edge, approached at 45 degrees.
    World edge;
    edge.gravity = Vec3::Zero();
    edge.set_particle_model(l);
    edge.add_wall(std::make_unique<MeshWall>("box", box));
    const double dist = r - 1e-4;
    const Vec3 dir = Vec3(-1, 0, 1).normalized();
    add_sphere(edge, Vec3(0, 0.05, 0.1) + dist * dir, Vec3::Zero(), Vec3::Zero());
    edge.step();
    const Vec3 off = edge.particles.x[0] - Vec3(0, 0.05, 0.1);  // from the edge, which runs along y
    const Vec3 radial(off.x(), 0, off.z());
    EXPECT_EQ(edge.wall_contacts(), 1u);
    EXPECT_LT(rel(edge.wall_force(0), kn * (r - radial.norm()) * radial.normalized()), 1e-9);
}

TEST(sphere_in_tessellated_pipe, converges_to_the_cylinder) {
    // A pipe along z, gravity along -x: the sphere rests on the inner bottom.
    // Smooth cylinder: centre at R - r + m g / K from the axis. Facets lie inside
    // the circle, so the sphere sits nearer the axis by about r (pi/N)^2 / 2.
    const double big_r = 0.05, m = sphere_mass(r, rho);
    std::vector<double> error;
    for (int n : {16, 64, 256}) {
        World w;
        w.dt = 2e-5;
        w.gravity = Vec3(-g, 0, 0);
        w.set_particle_model(
            law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.2"}}},
                 {"tangential_spring", {{"stiffness", "1e4"}, {"friction", "0.5"}}}}));
        w.add_wall(std::make_unique<MeshWall>("pipe", pipe_mesh(big_r, -0.05, 0.05, n, 4)));
        add_sphere(w, Vec3(-(big_r - r), 0, 0), Vec3::Zero(), Vec3::Zero());
        w.run(10000);
        error.push_back(std::abs(w.particles.x[0].head<2>().norm() - (big_r - r + m * g / kn)));
    }
    EXPECT_LT(error[1], error[0] / 8);  // second order: a 4x finer pipe is 16x closer
    EXPECT_LT(error[2], error[1] / 8);
    EXPECT_LT(error[2], 1e-6);
}

TEST(sphere_on_tessellated_hopper, converges_to_the_cone) {
    // A hopper wall: a cone from radius 10 mm at z = 0 to 100 mm at z = 100 mm,
    // 48 degrees from horizontal. The sphere rests on it by friction (mu = 1.5 >
    // tan 48) with rolling blocked; on the smooth cone its centre would sit at
    // r - m g cos(beta)/K from the surface. Facets are chords: the error falls
    // as the square of the facet angle.
    const double m = sphere_mass(r, rho), beta = std::atan2(0.1, 0.09);
    auto smooth_distance = [](const Vec3& x) {  // from the cone surface, in the (rho, z) plane
        const Eigen::Vector2d a(0.01, 0), b(0.1, 0.1), p(x.head<2>().norm(), x.z());
        const Eigen::Vector2d t = (b - a).normalized();
        return std::abs((p - a).x() * t.y() - (p - a).y() * t.x());
    };
    std::vector<double> error;
    for (int n : {16, 64, 256}) {
        World w;
        w.dt = 2e-5;
        w.set_particle_model(
            law({{"voigt_normal", {{"stiffness", num(kn)}, {"restitution", "0.2"}}},
                 {"tangential_spring",
                  {{"stiffness", "1e4"}, {"damping", "0.05"}, {"friction", "1.5"}}},
                 {"rolling_friction", {{"coefficient", "4"}, {"lever", "particle_radius"}}}}));
        w.add_wall(std::make_unique<MeshWall>("hopper", cone_mesh(0.01, 0, 0.1, 0.1, n)));
        // At a facet's middle (azimuth pi/n), where the facet lies cos(pi/n) nearer
        // the axis than the cone, on the facet at height 50 mm, moved r - d_eq
        // along the cone's normal (in the plane of that azimuth).
        const double phi = std::numbers::pi / n;
        const Eigen::Vector2d on(0.055 * std::cos(phi), 0.05),
            normal(-std::sin(beta), std::cos(beta));
        const Eigen::Vector2d c = on + (r - m * g * std::cos(beta) / kn) * normal;
        add_sphere(w, Vec3(c.x() * std::cos(phi), c.x() * std::sin(phi), c.y()), Vec3::Zero(),
                   Vec3::Zero());
        w.run(10000);
        EXPECT_LT(w.particles.v[0].norm(), 1e-4) << "n = " << n;
        error.push_back(
            std::abs(smooth_distance(w.particles.x[0]) - (r - m * g * std::cos(beta) / kn)));
    }
    EXPECT_LT(error[1], error[0] / 8);
    EXPECT_LT(error[2], error[1] / 8);
    // Bounded by the chord's sagitta at the contact, rho (1 - cos(pi/256)) = 4 um.
    EXPECT_LT(error[2], 0.055 * (1 - std::cos(std::numbers::pi / 256)))
        << error[0] << " " << error[1];
}

TEST(conveyor, carries_a_particle_at_the_belt_speed) {
    RigidMotionSpec belt;
    belt.conveyor = Vec3(0.1, 0, 0);
    World w;
    w.dt = 2e-5;
    w.set_particle_model(full_law(4.0));  // rolling blocked: the particle rides
    w.add_wall(std::make_unique<MeshWall>("belt", rectangle_mesh(-0.5, 0.5, -0.1, 0.1, 0, 20, 4),
                                          SearchBackend::embree, belt));
    add_sphere(w, Vec3(0, 0, r - sphere_mass(r, rho) * g / kn), Vec3::Zero(), Vec3::Zero());
    w.run(25000);
    EXPECT_NEAR(w.particles.v[0].x(), 0.1, 1e-4);
}

TEST(moving_mesh, motion_runs_from_start_to_stop_only) {
    RigidMotionSpec spec;
    spec.velocity = Vec3(1, 0, 0);
    spec.start_time = 0.105;
    spec.stop_time = 0.305;
    RigidMotion motion(spec);
    Pose pose;
    for (int k = 1; k <= 50; ++k) motion.advance(pose, 0.01 * k, 0.01);  // to t = 0.5 s
    // The 20 steps ending at 0.11 .. 0.30 (t in [start, stop)) move it by 1 m/s x 0.01 s.
    EXPECT_NEAR(pose.translation.x(), 0.20, 1e-12);
    EXPECT_EQ(motion.velocity_at(Vec3::Zero(), 0.4), Vec3::Zero());
    // still(): the contact stage skips velocity_at for a wall that says so.
    EXPECT_TRUE(motion.still(0.1));
    EXPECT_FALSE(motion.still(0.2));
    EXPECT_TRUE(motion.still(0.4));
    RigidMotionSpec belt;
    belt.conveyor = Vec3(0, 0.1, 0);
    EXPECT_FALSE(RigidMotion(belt).still(0.0));
    RigidMotionSpec turn;
    turn.angular_velocity = Vec3(0, 0, 1);
    EXPECT_FALSE(RigidMotion(turn).still(0.0));
    EXPECT_TRUE(RigidMotion().still(0.0));
}

TEST(moving_mesh, starts_on_an_event_and_carries_the_particle) {
    RigidMotionSpec pallet;
    pallet.velocity = Vec3(0.0318, 0, 0);
    pallet.on_event = true;
    World w;
    w.dt = 2e-5;
    w.skin = 0.001;
    w.set_particle_model(full_law(4.0));
    const int k = w.add_wall(std::make_unique<MeshWall>(
        "pallet", rectangle_mesh(-0.2, 0.2, -0.1, 0.1, 0, 8, 4), SearchBackend::cgal, pallet));
    add_sphere(w, Vec3(0, 0, r - sphere_mass(r, rho) * g / kn), Vec3::Zero(), Vec3::Zero());
    w.run(5000);
    EXPECT_LT(std::abs(w.particles.x[0].x()), 1e-6);  // waits for the event
    static_cast<MeshWall&>(w.wall(k)).motion().start();
    w.run(50000);  // 1 s
    EXPECT_NEAR(w.particles.v[0].x(), 0.0318, 1e-4);
    EXPECT_NEAR(w.particles.x[0].x(), 0.0318 * 1.0, 2e-3);  // less the start-up slip
    EXPECT_GT(w.rebuilds(), 10u);                           // the moving mesh triggered rebuilds
}

// MeshWall::touches skips the triangles that lie in the plane of a face contact
// it already found (they could only add edge or corner contacts in that plane,
// which the merge drops). What it reports must therefore not depend on the
// order of the candidates: nearest first (most skipped), reversed (the face
// found last, nothing skipped) and shuffled must agree, at spheres all over a
// tessellated box: on faces, along edges, in corners, inside and outside.
TEST(mesh_contact, touches_do_not_depend_on_the_order_of_candidates) {
    TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.1), 20, true);
    LoadReport rep;
    clean_mesh(box, 1e-9, rep);
    const MeshWall wall("box", box);
    std::mt19937_64 rng(7);
    int compared = 0, with_two = 0;
    for (int s = 0; s < 4000; ++s) {
        const Vec3 x = place_near_box(rng);
        std::vector<std::uint32_t> cand;
        wall.candidates(x, r, 0.002, cand);
        std::vector<WallTouch> sorted, reversed, shuffled;
        wall.touches(x, r, cand, sorted);
        std::vector<std::uint32_t> rev(cand.rbegin(), cand.rend()), mix = cand;
        std::shuffle(mix.begin(), mix.end(), rng);
        wall.touches(x, r, rev, reversed);
        wall.touches(x, r, mix, shuffled);
        for (const auto* other : {&reversed, &shuffled}) {
            ASSERT_EQ(sorted.size(), other->size()) << "at " << x.transpose();
            for (std::size_t k = 0; k < sorted.size(); ++k) {
                EXPECT_EQ(sorted[k].feature, (*other)[k].feature) << "at " << x.transpose();
                EXPECT_NEAR(sorted[k].overlap, (*other)[k].overlap, 1e-15);
                EXPECT_LT((sorted[k].normal - (*other)[k].normal).norm(), 1e-12);
            }
        }
        compared += !sorted.empty();
        with_two += sorted.size() >= 2;
    }
    // The sample reaches faces, and edges or corners with two or more contacts.
    EXPECT_GT(compared, 1000);
    EXPECT_GT(with_two, 50);
}

// A sphere whose centre projects inside a triangle takes the projection as its
// contact point without the general closest point (MeshWall::FaceTest). Over
// an irregular floor and the corners of a box, the deepest contact must be the
// nearest point of the whole mesh by closest_point_on_triangle: overlap to
// 1e-15 m (round-off of a 4 mm radius) and normal to 1e-9. It fails if the
// shortcut takes a centre outside its triangle, or flips the normal.
TEST(mesh_contact, the_face_shortcut_gives_the_nearest_point_of_the_mesh) {
    TriangleMesh floor = rectangle_mesh(-0.05, 0.05, -0.05, 0.05, 0, 20, 20, 0.35, 3);
    TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.1), 10, true);
    LoadReport rep;
    clean_mesh(box, 1e-9, rep);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> across(-0.05, 0.05), height(-0.9 * r, 0.9 * r);
    int compared = 0;
    for (const TriangleMesh* mesh : {&floor, &box}) {
        const MeshWall wall("wall", *mesh);
        for (int s = 0; s < 3000; ++s) {
            const Vec3 x =
                mesh == &floor ? Vec3(across(rng), across(rng), height(rng)) : place_near_box(rng);
            std::vector<std::uint32_t> cand;
            wall.candidates(x, r, 0.002, cand);
            std::vector<WallTouch> found;
            wall.touches(x, r, cand, found);
            double nearest = HUGE_VAL;
            Vec3 foot = Vec3::Zero();
            for (std::uint32_t t = 0; t < mesh->triangles.size(); ++t) {
                const Vec3 p = closest_point_on_triangle(x, mesh->corner(t, 0), mesh->corner(t, 1),
                                                         mesh->corner(t, 2))
                                   .point;
                if ((x - p).norm() < nearest) {
                    nearest = (x - p).norm();
                    foot = p;
                }
            }
            if (nearest >= r) {
                EXPECT_TRUE(found.empty()) << "at " << x.transpose();
                continue;
            }
            ASSERT_FALSE(found.empty()) << "at " << x.transpose();
            EXPECT_NEAR(found[0].overlap, r - nearest, 1e-15) << "at " << x.transpose();
            EXPECT_LT((found[0].normal - (x - foot) / nearest).norm(), 1e-9)
                << "at " << x.transpose();
            ++compared;
        }
    }
    EXPECT_GT(compared, 3000);
}

// MeshWall::candidates leaves out the inner triangles of a flat patch that a
// sphere moving less than skin / 2 cannot have under its centre. Whatever the
// sphere does within that move, its contacts must be those it finds with every
// triangle within r + skin; and on a finely tessellated box most candidates must
// go (the test fails if the filter leaves out nothing, or too much).
TEST(mesh_contact, candidates_leave_out_only_triangles_the_sphere_cannot_feel) {
    TriangleMesh box = box_mesh(Vec3(0, 0, 0), Vec3(0.1, 0.1, 0.1), 50, true);  // 2 mm squares
    LoadReport rep;
    clean_mesh(box, 1e-9, rep);
    const MeshWall wall("box", box);
    constexpr double skin = 0.002;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> step(-1, 1);
    std::size_t kept = 0, all = 0, kept_mid = 0, all_mid = 0;
    int compared = 0, with_two = 0;
    for (int s = 0; s < 3000; ++s) {
        const Vec3 x0 = place_near_box(rng);
        std::vector<std::uint32_t> cand, every;
        wall.candidates(x0, r, skin, cand);
        // The same range with a skin over 4 r turns the filter off: every
        // triangle within r + skin, nearest first.
        wall.candidates(x0, (r + skin) / 6, 5 * (r + skin) / 6, every);
        kept += cand.size();
        all += every.size();
        // Over the floor, 10 mm or more from the walls: the patch all around.
        const bool mid_floor = x0.z() > 0 && x0.z() < r && x0.x() > 0.01 && x0.x() < 0.09 &&
                               x0.y() > 0.01 && x0.y() < 0.09;
        kept_mid += mid_floor ? cand.size() : 0;
        all_mid += mid_floor ? every.size() : 0;
        for (int m = 0; m < 4; ++m) {
            Vec3 dx(step(rng), step(rng), step(rng));
            const Vec3 x = x0 + dx * (0.5 * skin / std::max(dx.norm(), 1.0) * 0.999);
            std::vector<WallTouch> from_kept, from_every;
            wall.touches(x, r, cand, from_kept);
            wall.touches(x, r, every, from_every);
            ASSERT_EQ(from_kept.size(), from_every.size()) << "at " << x.transpose();
            for (std::size_t k = 0; k < from_kept.size(); ++k) {
                EXPECT_EQ(from_kept[k].feature, from_every[k].feature) << "at " << x.transpose();
                EXPECT_EQ(from_kept[k].overlap, from_every[k].overlap);
                EXPECT_EQ(from_kept[k].normal, from_every[k].normal);
            }
            compared += !from_kept.empty();
            with_two += from_kept.size() >= 2;
        }
    }
    EXPECT_GT(compared, 3000);
    EXPECT_GT(with_two, 200);
    // Over the middle of the floor (2 mm squares, r = 4 mm, skin 2 mm) a sphere
    // keeps the few triangles within skin / 2 of its centre's foot, of about 30
    // within r + skin (measured: 9%); near the box's edges and corners it keeps
    // whole patches (56% overall).
    EXPECT_GT(all_mid, 1000u);
    EXPECT_LT(static_cast<double>(kept_mid), 0.2 * static_cast<double>(all_mid));
    EXPECT_GT(kept_mid, 0u);
    EXPECT_LT(static_cast<double>(kept), 0.8 * static_cast<double>(all));
}

// Wall::bounds lets the world skip the spheres far from a wall at a rebuild:
// a sphere farther from the box than r + skin must have no candidates, at
// rest (the mesh's own box) and turned and moved to any pose (the box of its
// corners there). Spheres all around a box that turns about a slanted axis;
// the test is not empty (some spheres are skipped, some have candidates).
TEST(mesh_contact, a_sphere_beyond_the_bounds_of_a_wall_has_no_candidates) {
    RigidMotionSpec turn;
    turn.angular_velocity = Vec3(0.3, 1.1, -0.7);
    turn.velocity = Vec3(0.02, -0.01, 0.03);
    turn.centre = Vec3(0.05, 0.02, 0.0);
    MeshWall wall("box", box_mesh(Vec3(0, 0, 0), Vec3(0.1, 0.05, 0.08), 4, true),
                  SearchBackend::embree, turn);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> around(-0.08, 0.18);
    const double skin = 0.002, range = r + skin;
    int skipped = 0, with_candidates = 0;
    for (int pose = 0; pose < 6; ++pose) {
        Vec3 lo, hi;
        wall.bounds(lo, hi);
        for (const Vec3& v : wall.mesh().vertices) {
            const Vec3 w = wall.pose().to_world(v);
            EXPECT_TRUE((w.array() >= lo.array()).all() && (w.array() <= hi.array()).all())
                << "pose " << pose;
        }
        for (int s = 0; s < 3000; ++s) {
            const Vec3 x(around(rng), around(rng), around(rng));
            std::vector<std::uint32_t> cand;
            wall.candidates(x, r, skin, cand);
            with_candidates += !cand.empty();
            if (box_distance2(x, lo, hi) <= range * range) continue;
            ++skipped;
            EXPECT_TRUE(cand.empty()) << "pose " << pose << ", sphere at " << x.transpose();
        }
        wall.advance(0.4 * (pose + 1), 0.4);  // 0.4 s a pose: turned by about 0.5 rad each
    }
    EXPECT_GT(skipped, 1000);
    EXPECT_GT(with_candidates, 200);
}

// A sphere inside a shell of facets, each tangent to a sphere of 0.9 r about
// its centre in its own direction (100 directions about 20 degrees apart,
// merged only within 1 degree): every facet is a face contact of its own,
// 0.1 r deep, and each must be reported, however many (a sphere in a finely
// tessellated bowl or corner; touches once kept the first 64 and dropped the
// rest without a word).
TEST(mesh_contact, a_sphere_touching_a_hundred_facets_feels_every_one) {
    constexpr int facets = 100;
    TriangleMesh shell;
    const double rho_shell = 0.9 * r, size = 0.05 * r;
    for (int k = 0; k < facets; ++k) {
        // Fibonacci directions on the sphere.
        const double z = 1 - (2.0 * k + 1) / facets, ring = std::sqrt(1 - z * z);
        const double phi = k * std::numbers::pi * (3 - std::sqrt(5.0));
        const Vec3 n(ring * std::cos(phi), ring * std::sin(phi), z);
        const Vec3 a = n.unitOrthogonal(), b = n.cross(a);
        const Vec3 c = rho_shell * n;
        const auto first = static_cast<std::uint32_t>(shell.vertices.size());
        for (int v = 0; v < 3; ++v) {
            const double t = 2 * std::numbers::pi * v / 3;
            shell.vertices.push_back(c + size * (std::cos(t) * a + std::sin(t) * b));
        }
        shell.triangles.push_back({first, first + 1, first + 2});
    }
    shell.build_topology();
    const MeshWall wall("shell", shell, SearchBackend::embree, {}, 1.0);
    std::vector<std::uint32_t> cand;
    wall.candidates(Vec3::Zero(), r, 0.0, cand);
    ASSERT_EQ(cand.size(), static_cast<std::size_t>(facets));
    std::vector<WallTouch> touches;
    wall.touches(Vec3::Zero(), r, cand, touches);
    ASSERT_EQ(touches.size(), static_cast<std::size_t>(facets));
    for (const WallTouch& t : touches) {
        EXPECT_NEAR(t.overlap, 0.1 * r, 1e-12);
        EXPECT_NEAR(t.normal.norm(), 1.0, 1e-12);
        EXPECT_NEAR(t.point.norm(), rho_shell, 1e-12);
    }
}
