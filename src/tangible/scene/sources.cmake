target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/upright.cpp
  ${CMAKE_CURRENT_LIST_DIR}/camera.cpp
  ${CMAKE_CURRENT_LIST_DIR}/registration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_subset.cpp
  ${CMAKE_CURRENT_LIST_DIR}/workspace.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_setup.cpp
  ${CMAKE_CURRENT_LIST_DIR}/walkthrough.cpp
  ${CMAKE_CURRENT_LIST_DIR}/alignment.cpp
  ${CMAKE_CURRENT_LIST_DIR}/relief.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_relief.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_model_cache.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_session.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_prefetcher.cpp)
