// Writes the generated equipment meshes of geometry/ (see geometry/README.md).
// Build: cmake --build build --target make_geometry; run: build/src/make_geometry geometry
#include <cstdio>
#include <string>

#include "mesh/mesh_writer.hpp"
#include "mesh/shapes.hpp"

int main(int argc, char** argv) {
    using namespace sinterdem;
    const std::string root = argc > 1 ? argv[1] : "geometry";
    // The pour box: 200 x 200 x 300 mm, open top, origin at the centre of the floor, in mm;
    // ten triangles, like shared/bench/liggghts_settled_bed/box.stl.
    TriangleMesh box = box_mesh(Vec3(-100, -100, 0), Vec3(100, 100, 300), 1, true);
    write_mesh(box, root + "/pour/box.stl", MeshFormat::stl_ascii);
    std::printf("wrote %s/pour/box.stl (%zu triangles)\n", root.c_str(), box.triangles.size());
    return 0;
}
