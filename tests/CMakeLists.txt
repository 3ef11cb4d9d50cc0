find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that read ../shared/data skip with a visible message where it is absent.
set(TANGIBLE_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "The shared real reconstructions")

add_library(tangible_test_support STATIC support/test_support.cpp)
target_link_libraries(tangible_test_support PUBLIC tangible::core GTest::gtest tangible_warnings)
target_compile_definitions(tangible_test_support PUBLIC TANGIBLE_SHARED_DATA="${TANGIBLE_SHARED_DATA}")

# The counting operator new and delete of the allocation tests: an object library, so a test
# binary links it whole (support/counting_allocator.h).
add_library(tangible_counting_allocator OBJECT support/counting_allocator.cpp)
target_link_libraries(tangible_counting_allocator PRIVATE tangible_warnings)

# The tests that hold a real 1 kHz thread and judge its timing (a gtest filter). They run one
# at a time (RUN_SERIAL, label "realtime"): beside another test on a 2-core machine the
# thread lost 16 deadlines in half a second, a measure of the neighbour, not of the loop.
set(TANGIBLE_REALTIME_TESTS "*RealTime*:*RealThread*:UdpEndToEnd.*:ServoAllocation.*")

# The tests that read the real reconstructions in ../shared or make a full sample scene (label
# "slow"): scripts/test runs them once, in Release, and not again under the sanitizers.
set(TANGIBLE_SLOW_TESTS "Real*:ReadPlyShared.*:Shared*:StressRegression.*:UniformGridRealData.*:CliScene.*:ColmapScene.*:Replay.RealMesh*:CliSample.*:ViewerTest.*:SampleViewerTest.*:SampleAlignment.*:VerbFunctionsSample.*")

# Discovers a test binary's tests in three groups: the real-time ones (RUN_SERIAL, label
# "realtime"), the slow ones (label "slow"), and the rest; `labels` go on all of them.
function(tangible_discover_tests name labels)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${TANGIBLE_REALTIME_TESTS}:${TANGIBLE_SLOW_TESTS}"
                       PROPERTIES TIMEOUT 600 LABELS "${labels}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${TANGIBLE_SLOW_TESTS}-${TANGIBLE_REALTIME_TESTS}"
                       PROPERTIES TIMEOUT 600 LABELS "${labels};slow")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${TANGIBLE_REALTIME_TESTS}"
                       PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE LABELS "${labels};realtime")
endfunction()

# One test binary per module.
function(tangible_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE tangible_test_support GTest::gtest_main tangible_warnings TBB::tbb)
  tangible_discover_tests(${name} "")
endfunction()

tangible_add_test(test_core core/test_file_io.cpp)

# io tests (PLY, OBJ, the trajectory and trace CSVs)
tangible_add_test(test_io io/test_ply.cpp io/test_obj.cpp io/test_csv.cpp io/test_exif.cpp)
target_sources(test_io PRIVATE io/test_mvei.cpp)

# mesh tests (weld, clean, topology, normals)
tangible_add_test(test_mesh mesh/test_clean.cpp mesh/test_fill_holes.cpp mesh/test_topology.cpp mesh/test_parallel_steps.cpp mesh/test_vertex_order.cpp)

# spatial tests (triangle-box overlap, uniform grid, segment walk)
tangible_add_test(test_spatial spatial/test_tri_box_overlap.cpp spatial/test_uniform_grid.cpp spatial/test_segment_walk.cpp spatial/test_clear_blocks.cpp)
target_link_libraries(test_spatial PRIVATE tangible_counting_allocator)

# collision and haptics tests (ray-triangle, closest feature, tracker, detector, force)
tangible_add_test(test_collision collision/collision_fixtures.cpp collision/test_ray_triangle.cpp collision/test_closest_feature.cpp collision/test_tracker.cpp collision/test_detector.cpp collision/test_god_object.cpp haptics/test_force_model.cpp collision/test_oracle.cpp collision/test_real_mesh.cpp collision/test_stress_regression.cpp)
target_link_libraries(test_collision PRIVATE tangible_counting_allocator)

# prep tests (pipeline, cache)
tangible_add_test(test_prep prep/test_cache.cpp prep/test_real_mesh.cpp)

# render tests (headless OpenGL through EGL: the composition, sample photos)
# Label "gl": scripts/test runs these under ASan without leak detection, since Mesa's
# llvmpipe leaves two small blocks per context in a driver it unloads, which LSan cannot name.
add_executable(test_render render/render_fixtures.cpp render/test_photo_view.cpp render/test_mesh_photo.cpp
               render/test_real_frame.cpp render/test_sample_alignment.cpp)
target_link_libraries(test_render PRIVATE tangible_test_support tangible::render GTest::gtest_main tangible_warnings)
tangible_discover_tests(test_render gl)

# viewer tests (a real GLFW window, in a virtual X display through xvfb-run where no display is
# set; without either they skip with a message)
add_executable(test_viewer viewer/test_viewer.cpp viewer/test_viewer_sample.cpp)
target_link_libraries(test_viewer PRIVATE tangible_test_support tangible::render GTest::gtest_main tangible_warnings)
set_target_properties(test_viewer PROPERTIES CROSSCOMPILING_EMULATOR "${CMAKE_CURRENT_SOURCE_DIR}/viewer/under-xvfb")
tangible_discover_tests(test_viewer gl)

# cli tests (the tangible program as a user runs it)
tangible_add_test(test_cli cli/test_cli.cpp)
target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE TANGIBLE_CLI_PATH="$<TARGET_FILE:tangible>")
add_dependencies(test_cli tangible)
# the verbs called as functions (run_info, run_render) on a mesh and a tiny sample scene
target_sources(test_cli PRIVATE cli/test_verb_functions.cpp)
target_link_libraries(test_cli PRIVATE tangible_cli_verbs)

# scene tests (MVE and COLMAP readers, camera models, eq. 2-6, clipping, workspaces, walkthrough)
tangible_add_test(test_scene scene/test_mve_scene.cpp scene/test_colmap_model.cpp scene/test_camera.cpp scene/test_view_subset.cpp scene/test_workspace.cpp scene/test_walkthrough.cpp scene/test_real_scene.cpp scene/test_scene_session.cpp scene/test_upright.cpp)
target_sources(test_scene PRIVATE scene/test_relief.cpp scene/test_view_relief.cpp)

# servo loop, force model, trace and device tests (the devices against stand-in SDK libraries)
tangible_add_test(test_haptics haptics/haptics_fixtures.cpp haptics/test_state_channel.cpp haptics/test_tick_timing.cpp haptics/test_servo_loop.cpp haptics/test_servo_alloc.cpp haptics/test_replay.cpp
                  devices/test_udp.cpp devices/test_devices.cpp devices/test_openhaptics_fake.cpp devices/test_dhd_fake.cpp)
add_library(tangible_fake_hd MODULE devices/fake_hd.cpp)
target_link_libraries(tangible_fake_hd PRIVATE Threads::Threads)
add_library(tangible_fake_dhd MODULE devices/fake_dhd.cpp)
target_link_libraries(test_haptics PRIVATE nlohmann_json::nlohmann_json tangible_counting_allocator ${CMAKE_DL_LIBS})
target_compile_definitions(test_haptics PRIVATE TANGIBLE_DEVICE_SIM_PATH="$<TARGET_FILE:tangible-device-sim>"
                                                TANGIBLE_FAKE_HD_PATH="$<TARGET_FILE:tangible_fake_hd>"
                                                TANGIBLE_FAKE_DHD_PATH="$<TARGET_FILE:tangible_fake_dhd>")
add_dependencies(test_haptics tangible-device-sim tangible_fake_hd tangible_fake_dhd)

# sample tests (make-sample: geometry, defects, MVE writer)
tangible_add_test(test_sample sample/test_sample.cpp)

# fuzz regression tests (inputs the fuzz/ targets found crashing)
tangible_add_test(test_fuzz_regressions fuzz_regressions/test_fuzz_regressions.cpp)

# install test: `cmake --install` into a fresh prefix, a consumer built with
# find_package(tangible) against it and run on a mesh (label "slow": once, in Release)
add_test(NAME InstallConsumer.FindPackage
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-consumer -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX=${CMAKE_CXX_COMPILER} -P ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.cmake)
set_tests_properties(InstallConsumer.FindPackage PROPERTIES LABELS "slow" TIMEOUT 600)

# `tangible run --device dhd` through the stand-in DHD library
target_compile_definitions(test_cli PRIVATE TANGIBLE_FAKE_DHD_PATH="$<TARGET_FILE:tangible_fake_dhd>")
add_dependencies(test_cli tangible_fake_dhd)
# the device's own workspace and force in `tangible run`, through the stand-in HD and DHD libraries
target_sources(test_cli PRIVATE devices/test_device_cli.cpp)
target_compile_definitions(test_cli PRIVATE TANGIBLE_FAKE_HD_PATH="$<TARGET_FILE:tangible_fake_hd>")
add_dependencies(test_cli tangible_fake_hd)
