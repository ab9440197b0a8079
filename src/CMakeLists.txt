# One library per floor; each links only the floors below it (DESIGN.md section 2).
add_library(sinterdem_core
  core/units.cpp core/particles.cpp core/insertion.cpp core/neighbour_list.cpp core/plane_wall.cpp core/world.cpp)
target_include_directories(sinterdem_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sinterdem_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX sinterdem_warnings)

add_library(sinterdem_contact
  contact/params.cpp contact/registry.cpp contact/contact_law.cpp
  contact/voigt_normal.cpp contact/adhesion.cpp contact/tangential_spring.cpp
  contact/rolling_friction.cpp)
target_link_libraries(sinterdem_contact PUBLIC sinterdem_core)
