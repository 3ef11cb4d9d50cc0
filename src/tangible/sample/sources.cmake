target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/sample_geometry.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mve_writer.cpp)
