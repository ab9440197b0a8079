cmake_minimum_required(VERSION 3.22)
project(sinterdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SINTERDEM_WERROR "Treat warnings as errors" ON)
option(SINTERDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SINTERDEM_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)

# The chosen dependencies, all from Debian's packages.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(CGAL REQUIRED)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(GTest REQUIRED)

add_library(sinterdem_warnings INTERFACE)
target_compile_options(sinterdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wconversion -Wno-sign-conversion $<$<BOOL:${SINTERDEM_WERROR}>:-Werror>)
if(SINTERDEM_FUZZ)
  target_compile_options(sinterdem_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  target_link_options(sinterdem_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(SINTERDEM_SANITIZE)
  target_compile_options(sinterdem_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(sinterdem_warnings INTERFACE -fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(SINTERDEM_FUZZ)
  add_subdirectory(fuzz)
endif()

enable_testing()
add_subdirectory(tests)
