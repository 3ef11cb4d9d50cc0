target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/ply.cpp
  ${CMAKE_CURRENT_LIST_DIR}/obj.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mesh_file.cpp)
target_sources(tangible_core PRIVATE ${CMAKE_CURRENT_LIST_DIR}/mvei.cpp)
