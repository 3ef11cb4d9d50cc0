# libFuzzer targets, one per reader (clang only; configure with -DTANGIBLE_FUZZ=ON and
# -DTANGIBLE_SANITIZE=address,undefined). scripts/fuzz builds and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "TANGIBLE_FUZZ needs clang (CC=clang CXX=clang++)")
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
tangible_add_fuzzer(fuzz_mvei)
