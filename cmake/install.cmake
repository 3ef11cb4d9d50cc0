# `cmake --install`: the libraries tangible::core and tangible::render (and tangible::tangible,
# both), their headers, the two programs, and a package config for find_package(tangible).
set(TANGIBLE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/tangible)

install(TARGETS tangible_core tangible_render tangible_all EXPORT tangibleTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS tangible tangible-device-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/src/tangible DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h" PATTERN "*.inl")
install(EXPORT tangibleTargets NAMESPACE tangible:: DESTINATION ${TANGIBLE_CMAKE_DIR})

include(CMakePackageConfigHelpers)
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/tangibleConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/tangibleConfig.cmake INSTALL_DESTINATION ${TANGIBLE_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/tangibleConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/tangibleConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/tangibleConfigVersion.cmake
  DESTINATION ${TANGIBLE_CMAKE_DIR})
