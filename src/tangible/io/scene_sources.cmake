# Scene readers (MVE folders, COLMAP models) and photo headers. Photos are read with Debian's
# libstb, whose libstb.so already holds the stb_image implementation.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)
target_link_libraries(tangible_core PRIVATE PkgConfig::STB)
# Photos' EXIF orientation (MVE's exif.blob, a COLMAP photo's own EXIF): Debian's libexif.
pkg_check_modules(EXIF REQUIRED IMPORTED_TARGET GLOBAL libexif)
target_link_libraries(tangible_core PRIVATE PkgConfig::EXIF)
target_sources(tangible_core PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/scene_data.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ini_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/image_info.cpp
  ${CMAKE_CURRENT_LIST_DIR}/image.cpp
  ${CMAKE_CURRENT_LIST_DIR}/exif.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scene_checks.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mve_scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/colmap_model.cpp)
