# One test binary; the tests sit in folders that mirror src/ plus physics/.
add_executable(sinterdem_tests
  core/units_test.cpp core/contact_lanes_test.cpp
  core/neighbour_list_test.cpp core/key_index_test.cpp
  core/determinism_test.cpp core/memory_policy_test.cpp
  core/insertion_test.cpp core/bed_height_test.cpp core/verlet_test.cpp core/team_test.cpp
  core/health_test.cpp core/state_test.cpp
  contact/bad_input_test.cpp
  case/case_test.cpp
  case/generated_walls_test.cpp
  case/particle_file_test.cpp
  analysis/angle_of_repose_test.cpp
  analysis/probe_settings_test.cpp
  analysis/porosity_test.cpp
  study/ergun_test.cpp
  study/porosity_map_test.cpp
  study/diagnose_test.cpp
  study/chi_squared_test.cpp
  app/bar_study_test.cpp
  app/model_study_test.cpp
  app/crosscode_test.cpp
  mesh/mesh_load_test.cpp
  mesh/mesh_search_test.cpp
  mesh/geometry_test.cpp
  mesh/bar_section_test.cpp
  io/vtk_test.cpp
  io/csv_test.cpp
  app/run_test.cpp
  app/resume_test.cpp
  app/events_test.cpp
  app/check_test.cpp
  app/plot_scripts_test.cpp
  app/tutorial_test.cpp
  app/wall_pressure_test.cpp
  app/output_intervals_test.cpp
  app/checkpoint_trust_test.cpp
  app/input_guard_test.cpp
  app/aor_case_test.cpp
  app/aor_stream_test.cpp
  app/charging_case_test.cpp
  app/bad_input_corpus_test.cpp
  app/blow_up_test.cpp
  app/liggghts_physics_test.cpp
  physics/normal_impact_test.cpp
  physics/friction_test.cpp
  physics/rolling_friction_test.cpp
  physics/liggghts_forms_test.cpp
  physics/adhesion_test.cpp
  physics/sjkr_cohesion_test.cpp
  physics/wall_load_test.cpp
  physics/capillary_bridge_test.cpp
  physics/energy_test.cpp
  physics/mesh_contact_test.cpp
  parallel/mpi_run_test.cpp)
target_link_libraries(sinterdem_tests PRIVATE sinterdem_case sinterdem_mesh sinterdem_io sinterdem_analysis sinterdem_study
                      GTest::gtest_main)
target_compile_definitions(sinterdem_tests PRIVATE
  SINTERDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SINTERDEM_BINARY="$<TARGET_FILE:sinterdem>"
  SINTERDEM_MAKE_GEOMETRY="$<TARGET_FILE:make_geometry>"
  SINTERDEM_BENCH="$<TARGET_FILE:bench_settled_bed>"
  SINTERDEM_MPIEXEC="${MPIEXEC_EXECUTABLE}")
add_dependencies(sinterdem_tests sinterdem make_geometry bench_settled_bed)
include(GoogleTest)
gtest_discover_tests(sinterdem_tests DISCOVERY_TIMEOUT 60)

# The Python module (python/), with Debian's /usr/bin/python3, when it is built.
if(TARGET _sinterdem)
  add_test(NAME python.module COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/python/module_test.py)
  add_test(NAME python.calibrate_with_scipy
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/examples/calibrate_with_scipy.py --quick)
  set_tests_properties(python.module python.calibrate_with_scipy PROPERTIES
                       ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()

# README.md's lists of the effects and the probe types are what the registries
# print (tools/readme_lists.py writes them), and the check fails a stale list.
add_test(NAME docs.readme_lists_are_the_registries
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/readme_lists.py --check
                 --sinterdem $<TARGET_FILE:sinterdem>)
add_test(NAME docs.readme_lists_check_fails_a_stale_list
         COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/readme_lists.py --self-test
                 --sinterdem $<TARGET_FILE:sinterdem>)
