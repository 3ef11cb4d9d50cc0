target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/servo_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/trace_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/replay.cpp)
