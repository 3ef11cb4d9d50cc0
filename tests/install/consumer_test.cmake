# The install test: `cmake --install` of the build tree into a fresh prefix, then a consumer
# project configured with find_package(tangible) against it, built, and run on a mesh that
# the installed `tangible make-mesh` writes. Run as
#   cmake -DBUILD_DIR=... -DCONSUMER_DIR=... -DWORK_DIR=... -DGENERATOR=... -DCXX=... -P consumer_test.cmake
foreach(var BUILD_DIR CONSUMER_DIR WORK_DIR GENERATOR CXX)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "consumer_test.cmake: ${var} is not set")
  endif()
endforeach()

function(run_step what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
run_step("cmake --install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
foreach(file include/tangible/prep/haptic_model.h lib/cmake/tangible/tangibleConfig.cmake bin/tangible)
  if(NOT EXISTS ${prefix}/${file})
    message(FATAL_ERROR "the install lacks ${file}")
  endif()
endforeach()
run_step("configuring the consumer" ${CMAKE_COMMAND} -S ${CONSUMER_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
         -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run_step("building the consumer" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)
run_step("the installed make-mesh" ${prefix}/bin/tangible make-mesh ${WORK_DIR}/sphere.ply --subdivisions 3)
run_step("the consumer" ${WORK_DIR}/build/consumer ${WORK_DIR}/sphere.ply)
message(STATUS "consumer: ${step_output}")
if(NOT step_output MATCHES "^1280 faces, 1920 edges, [1-9][0-9]* grid leaves")
  message(FATAL_ERROR "unexpected consumer output: ${step_output}")
endif()
