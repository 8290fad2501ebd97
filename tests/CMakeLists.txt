# Catch2 (v2) tests; every TEST_CASE is registered with CTest on its own
# through catch_discover_tests.
include(Catch)

add_library(seamgen_catch_main STATIC catch_main.cc)
target_link_libraries(seamgen_catch_main PUBLIC Catch2::Catch2)

# seamgen_add_test(NAME src... LIBS lib...)
function(seamgen_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE seamgen_catch_main seamgen_options ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    SEAMGEN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEAMGEN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}: "
    PROPERTIES SKIP_RETURN_CODE 4)
endfunction()

foreach(area mesh seams atlas eval kernels weights_format model apps trainer robustness batch api gltf install)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt")
    add_subdirectory(${area})
  endif()
endforeach()
add_subdirectory(blender)
