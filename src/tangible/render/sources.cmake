# tangible::render: OpenGL through libepoxy (GL 3.3 core), headless through EGL on Mesa;
# the viewer's window through GLFW and its panel through Dear ImGui (Debian's libimgui-dev).
# Only what draws links it: the servo loop, the headless verbs and most tests do not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
add_library(tangible_render STATIC
  ${CMAKE_CURRENT_LIST_DIR}/gl_objects.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gl_context.cpp
  ${CMAKE_CURRENT_LIST_DIR}/render_target.cpp
  ${CMAKE_CURRENT_LIST_DIR}/shapes.cpp
  ${CMAKE_CURRENT_LIST_DIR}/photo_view.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mesh_photo.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_frame.cpp)
add_library(tangible::render ALIAS tangible_render)
target_link_libraries(tangible_render PUBLIC tangible_core PkgConfig::EPOXY PRIVATE $<BUILD_INTERFACE:tangible_warnings>)

# The viewer: the window (GLFW) and its panel (Dear ImGui, whose Debian library holds the
# GLFW and OpenGL 3 backends).
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
target_sources(tangible_render PRIVATE ${CMAKE_CURRENT_LIST_DIR}/../viewer/viewer.cpp)
target_link_libraries(tangible_render PUBLIC PkgConfig::GLFW PRIVATE PkgConfig::IMGUI fmt::fmt)
