# libFuzzer targets, one per reader (clang only; configure with -DTANGIBLE_FUZZ=ON and
# -DTANGIBLE_SANITIZE=address,undefined). scripts/fuzz builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TANGIBLE_FUZZ needs clang (CC=clang CXX=clang++)")
endif()

# clang 14 cannot capture a structured binding in a lambda (C++20 P1381, clang >= 16), which
# io/colmap_model.cpp's write_colmap_binary does. Until that file names the capture
# (`[&bytes = bytes]`), the fuzz build compiles a copy with exactly that change; once the file
# no longer has the pattern, the original is built as is.
set(_colmap_src ${PROJECT_SOURCE_DIR}/src/tangible/io/colmap_model.cpp)
file(READ ${_colmap_src} _colmap_text)
string(FIND "${_colmap_text}" "[&bytes](FileWriter& w)" _colmap_at)
if(NOT _colmap_at EQUAL -1)
  string(REPLACE "[&bytes](FileWriter& w)" "[&bytes = bytes](FileWriter& w)" _colmap_text "${_colmap_text}")
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/colmap_model_clang14.cpp "${_colmap_text}")
  set_source_files_properties(${_colmap_src} DIRECTORY ${PROJECT_SOURCE_DIR}/src/tangible PROPERTIES HEADER_FILE_ONLY ON)
  target_sources(tangible_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/colmap_model_clang14.cpp)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_colmap_src})
endif()

# The library gets coverage instrumentation too, so the fuzzer sees the parsers' branches.
target_compile_options(tangible_core PRIVATE -fsanitize=fuzzer-no-link)

# Writes each target's seed corpus with the project's own writers (run by scripts/fuzz).
add_executable(tangible_fuzz_seeds make_seeds.cpp)
target_link_libraries(tangible_fuzz_seeds PRIVATE tangible::core TBB::tbb)

function(tangible_add_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE tangible::core TBB::tbb)
endfunction()

tangible_add_fuzzer(fuzz_ply)
tangible_add_fuzzer(fuzz_obj)
tangible_add_fuzzer(fuzz_mve)
tangible_add_fuzzer(fuzz_colmap_text)
tangible_add_fuzzer(fuzz_colmap_binary)
tangible_add_fuzzer(fuzz_trajectory_csv)
tangible_add_fuzzer(fuzz_udp_packet)
tangible_add_fuzzer(fuzz_cache)
