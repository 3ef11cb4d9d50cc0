target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/force_model.cpp)
