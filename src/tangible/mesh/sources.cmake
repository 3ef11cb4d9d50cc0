target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/exact_predicates.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clean.cpp
  ${CMAKE_CURRENT_LIST_DIR}/vertex_order.cpp
  ${CMAKE_CURRENT_LIST_DIR}/build_haptic_mesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fill_holes.cpp
  ${CMAKE_CURRENT_LIST_DIR}/neighbors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/generate.cpp)
