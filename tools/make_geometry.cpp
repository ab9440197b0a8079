// Writes the generated equipment meshes of geometry/ (see geometry/README.md).
// Build: cmake --build build --target make_geometry; run: build/src/make_geometry geometry
// All files are in millimetres.
#include <cstdio>
#include <string>

#include "mesh/mesh_writer.hpp"
#include "mesh/shapes.hpp"

namespace {

using namespace sinterdem;

void write(const TriangleMesh& m, const std::string& path) {
    write_mesh(m, path, MeshFormat::stl_ascii);
    std::printf("wrote %s (%zu triangles)\n", path.c_str(), m.triangles.size());
}

}  // namespace

int main(int argc, char** argv) {
    const std::string root = argc > 1 ? argv[1] : "geometry";
    // The pour box: 200 x 200 x 300 mm, open top, origin at the centre of the
    // floor; ten triangles, like shared/bench/liggghts_settled_bed/box.stl.
    write(box_mesh(Vec3(-100, -100, 0), Vec3(100, 100, 300), 1, true), root + "/pour/box.stl");

    // Angle of repose (z up, origin at the floor below the pipe's axis).
    // Pipe: 100 mm diameter, 200 mm tall, closed by a flat top on which the heap forms.
    TriangleMesh pipe = pipe_mesh(50, 0, 200, 96, 4);
    append_mesh(pipe, disk_mesh(Vec3(0, 0, 200), 50, 96));
    write(pipe, root + "/aor/pipe.stl");
    // Hopper: a cone from the 100 mm outlet at 150 mm above the pipe's top
    // (z = 350 mm) to 300 mm across at z = 500 mm: walls 56 degrees from horizontal.
    write(cone_mesh(50, 350, 150, 500, 96), root + "/aor/hopper.stl");
    // The gate under the outlet, which the case moves away to start the discharge.
    write(disk_mesh(Vec3(0, 0, 350), 55, 48), root + "/aor/gate.stl");
    // Floor: 800 x 800 mm.
    write(parallelogram_mesh(Vec3(-400, -400, 0), Vec3(800, 0, 0), Vec3(0, 800, 0), 4, 4),
          root + "/aor/floor.stl");

    // Charging (y up, x the pallet's travel, z across the 300 mm width).
    // Pallet: the floor from x = -300 to 1500 mm.
    write(parallelogram_mesh(Vec3(-300, 0, 0), Vec3(1800, 0, 0), Vec3(0, 0, 300), 18, 3),
          root + "/charging/pallet.stl");
    // Chute: 400 mm long at 45 degrees, its lower edge at x = 0, y = 800 mm,
    // rising upstream (-x); full width.
    write(parallelogram_mesh(Vec3(0, 800, 0), Vec3(-282.842712474619, 282.842712474619, 0),
                             Vec3(0, 0, 300), 4, 3),
          root + "/charging/chute.stl");
    // Side walls at z = 0 and z = 300 mm, 1800 mm long and 1200 mm tall.
    TriangleMesh sides =
        parallelogram_mesh(Vec3(-300, 0, 0), Vec3(1800, 0, 0), Vec3(0, 1200, 0), 6, 4);
    append_mesh(sides,
                parallelogram_mesh(Vec3(-300, 0, 300), Vec3(1800, 0, 0), Vec3(0, 1200, 0), 6, 4));
    write(sides, root + "/charging/side_walls.stl");
    // The seed's bar: 70 x 20 mm (70 tall in y, 20 across in z), centred at
    // z = 150 mm and y = 420 mm, lying along x from 0 to 600 mm.
    TriangleMesh bar = box_mesh(Vec3(0, 385, 140), Vec3(600, 455, 160), 1, false);
    flip_orientation(bar);  // box_mesh faces inward; a solid bar's face outward
    write(bar, root + "/charging/bar_70x20.stl");
    return 0;
}
