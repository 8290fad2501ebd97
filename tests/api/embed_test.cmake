# The embedding example (apps/examples/embed) as another project builds it:
# install the seamgen_dev component of this build into a fresh prefix,
# configure and build the example against that prefix alone, run it.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -DCXX=... [-DSANITIZE=ON] -P embed_test.cmake
file(REMOVE_RECURSE "${WORK_DIR}")
function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(run_out "${out}" PARENT_SCOPE)
endfunction()

run("install" "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --component seamgen_dev --prefix "${WORK_DIR}/prefix")

# The package holds the library, the three public headers and its CMake
# files, and names none of seamgen's own dependencies.
file(GLOB headers RELATIVE "${WORK_DIR}/prefix/include" "${WORK_DIR}/prefix/include/seamgen/*")
list(SORT headers)
if(NOT headers STREQUAL "seamgen/seamgen.h;seamgen/seamgen_c.h;seamgen/seamgen_io.h")
  message(FATAL_ERROR "installed headers: ${headers} (expected seamgen.h, seamgen_c.h and seamgen_io.h only)")
endif()
file(GLOB_RECURSE targets "${WORK_DIR}/prefix/*/seamgenTargets.cmake")
if(NOT targets)
  message(FATAL_ERROR "no seamgenTargets.cmake under ${WORK_DIR}/prefix")
endif()
file(READ "${targets}" text)
if(text MATCHES "TBB|OpenMesh|hwy|Eigen|seamgen_engine")
  message(FATAL_ERROR "${targets} names an internal dependency: ${CMAKE_MATCH_0}")
endif()

set(flags "")
if(SANITIZE)  # a sanitized libseamgen needs its runtime in the executable too
  set(flags "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined")
endif()
run("configure" "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/apps/examples/embed" -B "${WORK_DIR}/build"
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_COMPILER=${CXX}" "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" ${flags})
run("build" "${CMAKE_COMMAND}" --build "${WORK_DIR}/build")
run("embed_example" "${WORK_DIR}/build/embed_example")
message("${run_out}")
if(NOT run_out MATCHES "embed: ok")
  message(FATAL_ERROR "embed_example did not report ok")
endif()
