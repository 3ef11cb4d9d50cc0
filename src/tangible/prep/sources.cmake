target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/haptic_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cache.cpp)
