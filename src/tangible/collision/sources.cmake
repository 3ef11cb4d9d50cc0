target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/ray_triangle.cpp
  ${CMAKE_CURRENT_LIST_DIR}/closest_feature.cpp
  ${CMAKE_CURRENT_LIST_DIR}/active_primitive_tracker.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hybrid_detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/god_object.cpp
  ${CMAKE_CURRENT_LIST_DIR}/contact_detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pop_through_oracle.cpp)
