# Weights format: C++ reader tests, Python writer/reader tests, and a
# cross-language check (Python writes, C++ reads).
seamgen_add_test(test_weights SOURCES test_weights.cc LIBS seamgen_weights)

set(SEAMGEN_PYTHON /usr/bin/python3)
if(EXISTS ${SEAMGEN_PYTHON})
  add_test(NAME weights_python_unit
    COMMAND ${SEAMGEN_PYTHON} -m unittest -v test_seamgen_weights
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(weights_python_unit PROPERTIES
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")

  set(cross_file ${CMAKE_CURRENT_BINARY_DIR}/cross_python_written.sgw)
  add_test(NAME weights_cross_python_write
    COMMAND ${SEAMGEN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/write_cross_fixture.py ${cross_file})
  set_tests_properties(weights_cross_python_write PROPERTIES
    FIXTURES_SETUP weights_cross
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1")
  add_test(NAME weights_cross_cpp_read COMMAND test_weights "[cross]")
  set_tests_properties(weights_cross_cpp_read PROPERTIES
    FIXTURES_REQUIRED weights_cross
    ENVIRONMENT "SEAMGEN_CROSS_FILE=${cross_file}")
endif()
