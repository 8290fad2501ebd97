# The public API (seamgen/seamgen.h, seamgen/seamgen_c.h) through libseamgen:
# input validation, results in input ids, cancellation, the log sink and
# silence, C against C++, and (with the engine linked too) the per-component
# model seams against generate_seams over the whole mesh.
seamgen_add_test(test_api SOURCES test_api.cc
  LIBS seamgen_api seamgen_engine Threads::Threads)

# The C example, compiled as C (C99, pedantic), run; its output checked.
add_executable(c_api_example ${PROJECT_SOURCE_DIR}/apps/examples/c_api/example.c)
set_target_properties(c_api_example PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(c_api_example PRIVATE -Wall -Wextra -pedantic -Werror)
target_link_libraries(c_api_example PRIVATE seamgen_api)
add_test(NAME c_api_example COMMAND c_api_example)
set_tests_properties(c_api_example PROPERTIES
  PASS_REGULAR_EXPRESSION "charts: [1-9][0-9]*\n.*valid: 1,.*progress reached 100%.*bad mesh: invalid mesh: triangle 0, corner 2: vertex index 99 is out of range \\(8 vertices\\).*example: ok")

# apps/examples/embed built as another project would: against the installed
# package (cmake --install --component seamgen_dev), then run.
add_test(NAME api_embed_example
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/embed -DCXX=${CMAKE_CXX_COMPILER} -DSANITIZE=${SEAMGEN_SANITIZE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_test.cmake)
set_tests_properties(api_embed_example PROPERTIES TIMEOUT 300)

# Kept and forbidden seams, sharp-edge and UV-seam constraints: decoder, C++
# and C API, on a cylinder, a cube and a torus.
seamgen_add_test(test_constraints SOURCES test_constraints.cc
  LIBS seamgen_api seamgen_engine seamgen_test_meshes Threads::Threads)
target_include_directories(test_constraints PRIVATE "${PROJECT_SOURCE_DIR}/tests/mesh")

# The Python package (apps/python/seamgen, ctypes over the C API) against
# libseamgen and the seamgen binary: /usr/bin/python3 with numpy.
add_test(NAME api_python
  COMMAND /usr/bin/python3 -m unittest discover -v -s tests/api -t tests/api -p test_python.py
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(api_python PROPERTIES TIMEOUT 120 LABELS api
  ENVIRONMENT "SEAMGEN_LIBRARY=$<TARGET_FILE:seamgen_api>;SEAMGEN_BINARY=$<TARGET_FILE:seamgen>;PYTHONPATH=${PROJECT_SOURCE_DIR}/apps/python;PYTHONDONTWRITEBYTECODE=1")
