target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/sim_device.cpp
  ${CMAKE_CURRENT_LIST_DIR}/udp_device.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mouse_device.cpp
  ${CMAKE_CURRENT_LIST_DIR}/openhaptics_device.cpp
  ${CMAKE_CURRENT_LIST_DIR}/dhd_device.cpp)
# dlopen for the OpenHaptics and Force Dimension runtimes (libdl before glibc 2.34).
target_link_libraries(tangible_core PRIVATE ${CMAKE_DL_LIBS})
