# The `tangible` command line: one file per verb. The verbs are a library of their own, so
# tests can call the verbs that verbs.h names as functions.
add_library(tangible_cli_verbs STATIC
  cli_common.cpp
  device_spec.cpp
  verb_info.cpp
  verb_prep.cpp
  verb_make_mesh.cpp
  verb_project.cpp
  verb_check_alignment.cpp
  scene_info.cpp
  verb_replay.cpp
  verb_run.cpp
  verb_render.cpp
  verb_view.cpp
  verb_make_sample.cpp)
target_include_directories(tangible_cli_verbs PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tangible_cli_verbs PUBLIC tangible::core tangible::render CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      PRIVATE tangible_warnings)

add_executable(tangible main.cpp)
target_link_libraries(tangible PRIVATE tangible_cli_verbs tangible_warnings)
