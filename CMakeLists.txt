cmake_minimum_required(VERSION 3.25)
project(tangible VERSION 0.1.0 LANGUAGES C CXX)

# Options only matter when tangible is the top-level project.
option(TANGIBLE_WERROR "Treat warnings as errors (on in CI)" OFF)
option(TANGIBLE_NATIVE "Build with -march=native (local benchmarks only; say so when quoting numbers)" OFF)
option(TANGIBLE_BUILD_TESTS "Build the GoogleTest tests" ${PROJECT_IS_TOP_LEVEL})
option(TANGIBLE_BUILD_BENCH "Build the benchmarks (needs Embree and Assimp)" ${PROJECT_IS_TOP_LEVEL})
set(TANGIBLE_SANITIZE "" CACHE STRING "Sanitizers: address,undefined or thread (empty: none)")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(cmake/warnings.cmake)
include(cmake/dependencies.cmake)

add_subdirectory(src/tangible)
add_subdirectory(apps/tangible)
add_subdirectory(apps/tangible-device-sim)

if(TANGIBLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TANGIBLE_BUILD_BENCH)
  add_subdirectory(bench)
endif()
