# tangible-bench: benchmarks against the baselines a user would otherwise pick
# (Assimp for reading, Embree for collision). Built by default; not run by CTest except the
# small smoke runs below.
find_package(assimp REQUIRED)
find_package(benchmark REQUIRED)
find_package(embree 3 REQUIRED)

set(TANGIBLE_SHARED_DATA_FOR_BENCH "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real reconstructions")

add_executable(tangible-bench
  main.cpp
  bench_inputs.cpp
  bench_prep.cpp
  bench_relief.cpp
  bench_collide.cpp
  bench_latency.cpp
  bench_servo.cpp
  bench_stress.cpp
  collide_methods.cpp
  trajectories.cpp
  assimp_baseline.cpp
  markdown_table.cpp)
target_link_libraries(tangible-bench PRIVATE tangible::core assimp::assimp embree CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json tangible_warnings)
target_compile_definitions(tangible-bench PRIVATE TANGIBLE_SHARED_DATA="${TANGIBLE_SHARED_DATA_FOR_BENCH}"
  # collide.png's gnuplot script, read from the source tree at run time.
  TANGIBLE_BENCH_COLLIDE_PLOT="${CMAKE_CURRENT_SOURCE_DIR}/collide_plot.gp")

if(TANGIBLE_BUILD_TESTS)
  # Smoke run: the benchmark works end to end on a small size (skipped without ../shared).
  if(EXISTS "${TANGIBLE_SHARED_DATA_FOR_BENCH}/monstree/surface-L3-clean.ply")
    add_test(NAME bench_prep_smoke COMMAND tangible-bench prep --sizes 0.5 --repetitions 1
      --work-dir ${CMAKE_CURRENT_BINARY_DIR}/smoke)
    # Every view's relief on the shared scene, without the slow parts (a few seconds).
    add_test(NAME bench_relief_smoke COMMAND tangible-bench relief --no-full-size --no-preprocess)
    set_tests_properties(bench_relief_smoke PROPERTIES LABELS "slow")
  else()
    message(STATUS "bench_prep_smoke skipped: ${TANGIBLE_SHARED_DATA_FOR_BENCH} is absent")
  endif()
  # Pop-through stress on a small budget: fails on a pop-through, a NaN force or a force step
  # above its bound (the monstree part skips itself without ../shared).
  # The latency table on a small buffer, both page sizes (a second or so).
  add_test(NAME bench_latency_smoke COMMAND tangible-bench latency --sizes-mib 8 --paced-chains 50)
  add_test(NAME bench_stress_smoke COMMAND tangible-bench stress --ticks 20000 --sample-triangles 50000)
endif()
