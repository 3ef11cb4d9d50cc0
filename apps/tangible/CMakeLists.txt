# The `tangible` command line: one file per verb.
add_executable(tangible
  main.cpp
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
target_link_libraries(tangible PRIVATE tangible::core tangible::render CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json tangible_warnings)
