target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/tri_box_overlap.cpp
  ${CMAKE_CURRENT_LIST_DIR}/uniform_grid.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clear_blocks.cpp)
