# One test binary; the tests sit in folders that mirror src/ plus physics/.
add_executable(sinterdem_tests
  core/units_test.cpp
  core/neighbour_list_test.cpp
  core/determinism_test.cpp
  contact/bad_input_test.cpp
  physics/energy_test.cpp
  physics/normal_impact_test.cpp
  physics/friction_test.cpp
  physics/rolling_friction_test.cpp
  physics/adhesion_test.cpp)
target_link_libraries(sinterdem_tests PRIVATE sinterdem_contact GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(sinterdem_tests DISCOVERY_TIMEOUT 60)
