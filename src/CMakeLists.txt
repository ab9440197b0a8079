# One library per floor; each links only the floors below it (docs/architecture.md).
add_library(sinterdem_core
  core/units.cpp core/particles.cpp core/bed_height.cpp core/insertion.cpp core/sink.cpp core/params.cpp core/cell_grid.cpp core/neighbour_list.cpp core/plane_wall.cpp core/world.cpp core/world_contacts.cpp core/world_exchange.cpp core/memory_policy.cpp core/team.cpp)
target_include_directories(sinterdem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sinterdem_core PUBLIC Eigen3::Eigen Threads::Threads sinterdem_warnings)

# parallel/ runs a case on several processes (MPI): the only code that sees mpi.h.
add_library(sinterdem_parallel parallel/mpi_domain.cpp)
target_link_libraries(sinterdem_parallel PUBLIC sinterdem_core PRIVATE MPI::MPI_CXX)

add_library(sinterdem_contact
  contact/registry.cpp contact/contact_law.cpp
  contact/voigt_normal.cpp contact/adhesion.cpp contact/capillary_bridge.cpp contact/surface_adhesion.cpp contact/sjkr_cohesion.cpp contact/tangential_spring.cpp
  contact/rolling_friction.cpp)
target_link_libraries(sinterdem_contact PUBLIC sinterdem_core)

add_library(sinterdem_io io/atomic_file.cpp io/input_file.cpp io/vtk_writer.cpp)
target_link_libraries(sinterdem_io PUBLIC sinterdem_core PRIVATE ZLIB::ZLIB)

# Meshes: assimp loads, Embree and CGAL search and check; CGAL stays in two .cpp
# files (its headers are slow to compile).
add_library(sinterdem_mesh
  mesh/triangle_mesh.cpp mesh/closest_point.cpp mesh/mesh_loader.cpp mesh/ply_check.cpp mesh/mesh_check.cpp
  mesh/brute_force_search.cpp mesh/embree_search.cpp mesh/cgal_search.cpp
  mesh/rigid_motion.cpp mesh/mesh_wall.cpp mesh/flat_regions.cpp mesh/shapes.cpp mesh/mesh_writer.cpp mesh/triangle_box.cpp mesh/inside_mesh.cpp mesh/bar_section.cpp mesh/mesh_intersection.cpp)
target_link_libraries(sinterdem_mesh PUBLIC sinterdem_core sinterdem_io PRIVATE assimp::assimp embree CGAL::CGAL)

# case/ reads TOML into a Case and builds the world from it.
add_library(sinterdem_case case/table_reader.cpp case/particle_file.cpp case/case.cpp)
target_link_libraries(sinterdem_case PUBLIC sinterdem_contact sinterdem_mesh PRIVATE tomlplusplus::tomlplusplus)

add_library(sinterdem_analysis analysis/bed_statistics.cpp analysis/angle_of_repose.cpp analysis/porosity.cpp analysis/probe_registry.cpp
  analysis/probes/region_mass.cpp analysis/probes/flow_through_plane.cpp analysis/probes/bed_height_probe.cpp
  analysis/probes/angle_of_repose_probe.cpp analysis/probes/porosity_probe.cpp analysis/probes/centroid.cpp
  analysis/probes/wall_force.cpp)
target_link_libraries(sinterdem_analysis PUBLIC sinterdem_case PRIVATE tomlplusplus::tomlplusplus)

# study/ compares runs of a case with measurements and with each other.
add_library(sinterdem_study study/ergun.cpp study/porosity_map.cpp study/bar_study.cpp
  study/measurements.cpp study/model_study.cpp study/surrogate_calibration.cpp
  study/chi_squared.cpp study/diagnose.cpp)
target_link_libraries(sinterdem_study PUBLIC sinterdem_analysis PRIVATE tomlplusplus::tomlplusplus)
target_compile_options(sinterdem_study PRIVATE ${SINTERDEM_DENSE_EIGEN_OPTIONS})
# The commit the ledger records: the tree's HEAD at every build (not only when
# cmake configured it), written to a generated header.
set(SINTERDEM_STAMP ${CMAKE_CURRENT_BINARY_DIR}/generated/commit_stamp.hpp)
add_custom_target(sinterdem_commit_stamp
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${SINTERDEM_STAMP}
          -P ${PROJECT_SOURCE_DIR}/cmake/commit_stamp.cmake
  BYPRODUCTS ${SINTERDEM_STAMP})
add_dependencies(sinterdem_study sinterdem_commit_stamp)
target_include_directories(sinterdem_study PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

# The commands (app/): the sinterdem binary's, and the Python module's (python/).
add_library(sinterdem_app app/run_command.cpp app/check_command.cpp app/effects_command.cpp
  app/study_command.cpp app/run_pool.cpp app/model_commands.cpp)
target_link_libraries(sinterdem_app PUBLIC sinterdem_case sinterdem_analysis sinterdem_study sinterdem_io sinterdem_parallel)
# The plots of the study commands are drawn by the tools/ of this tree.
target_compile_definitions(sinterdem_app PRIVATE SINTERDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(sinterdem app/main.cpp)
target_link_libraries(sinterdem PRIVATE sinterdem_app CLI11::CLI11)
set_target_properties(sinterdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(sinterdem sinterdem_commit_stamp)  # --version
target_include_directories(sinterdem PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(make_geometry ${PROJECT_SOURCE_DIR}/tools/make_geometry.cpp)
target_link_libraries(make_geometry PRIVATE sinterdem_mesh)

add_executable(bench_settled_bed ${PROJECT_SOURCE_DIR}/tools/bench_settled_bed.cpp)
target_link_libraries(bench_settled_bed PRIVATE sinterdem_mesh sinterdem_contact sinterdem_analysis sinterdem_parallel)

# How long one CPU takes to read what another wrote (the cost where the ranges of
# a team of threads meet); see tools/results/settled_bed.md.
add_executable(core_to_core ${PROJECT_SOURCE_DIR}/tools/core_to_core.cpp)
target_link_libraries(core_to_core PRIVATE Threads::Threads sinterdem_warnings)

# What a pass of the team of threads costs against an OpenMP region (the only
# OpenMP in the build: the solver runs on core/team.hpp); see settled_bed.md.
find_package(OpenMP)
if(OpenMP_CXX_FOUND)
  add_executable(team_cost ${PROJECT_SOURCE_DIR}/tools/team_cost.cpp)
  target_link_libraries(team_cost PRIVATE sinterdem_core OpenMP::OpenMP_CXX)
endif()
