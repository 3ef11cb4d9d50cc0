# tangible::core: io, mesh, spatial, collision, haptics, devices, scene, prep. No OpenGL.
add_library(tangible_core STATIC)
add_library(tangible::core ALIAS tangible_core)
target_include_directories(tangible_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The build's own flags (sanitizers, warnings) stay out of what an installed consumer gets.
target_link_libraries(tangible_core
  PUBLIC Eigen3::Eigen Threads::Threads $<BUILD_INTERFACE:tangible_options>
  PRIVATE TBB::tbb $<BUILD_INTERFACE:tangible_warnings>)

# Each module lists its own sources, in dependency order.
include(core/sources.cmake)
include(io/sources.cmake)
include(io/scene_sources.cmake)
include(io/csv_sources.cmake)
include(mesh/sources.cmake)
include(spatial/sources.cmake)
include(collision/sources.cmake)
include(haptics/sources.cmake)
include(haptics/servo_sources.cmake)
include(devices/sources.cmake)
include(prep/sources.cmake)
include(scene/sources.cmake)
include(sample/sources.cmake)

# tangible::render: OpenGL (the viewer, headless rendering, sample photos).
include(render/sources.cmake)

# tangible::tangible: what other programs link (everything).
add_library(tangible_all INTERFACE)
target_link_libraries(tangible_all INTERFACE tangible_core tangible_render)
add_library(tangible::tangible ALIAS tangible_all)
set_target_properties(tangible_core PROPERTIES EXPORT_NAME core)
set_target_properties(tangible_render PROPERTIES EXPORT_NAME render)
set_target_properties(tangible_all PROPERTIES EXPORT_NAME tangible)
