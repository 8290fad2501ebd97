seamgen_add_test(test_cli SOURCES test_cli.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_cli seamgen)
seamgen_add_test(test_cli_cut SOURCES test_cli_cut.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_cli_cut seamgen)

# Independent seam checker (tests/apps/check_seams.py) against `seamgen seams`:
# on the bundled example always, and on real artist-UV'd assets when the
# shared data folder is present (skipped otherwise).
set(_shared "${PROJECT_SOURCE_DIR}/../shared/data")
if(NOT EXISTS "${_shared}" AND EXISTS "/work/shared/data")
  set(_shared "/work/shared/data")  # the project's machines keep it here
endif()
set(SEAMGEN_SHARED_DATA "${_shared}" CACHE PATH "Shared data folder (quaternius-cc0, ...)")
add_test(NAME check_seams_example
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_seams.py --seamgen $<TARGET_FILE:seamgen>
          ${PROJECT_SOURCE_DIR}/apps/examples/capsule.obj)
add_test(NAME check_seams_quaternius
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_seams.py --seamgen $<TARGET_FILE:seamgen>
          --dir ${SEAMGEN_SHARED_DATA}/quaternius-cc0)
set_tests_properties(check_seams_quaternius PROPERTIES SKIP_RETURN_CODE 4)
# `seamgen cut` says what it writes: the written OBJ, read by the same
# independent checker, has exactly the seams of the seams JSON, and the
# report's chart, non-disk chart and seam counts (check_seams.py --cut). On
# the bundled example, the fixture meshes and a polygon-rich prop (concave
# caps, non-planar quads), and on the shared real assets when present.
file(GLOB _fixture_objs "${PROJECT_SOURCE_DIR}/tests/data/fixture/*.obj")
add_test(NAME check_cut_agrees
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_seams.py --cut --seamgen $<TARGET_FILE:seamgen>
          ${PROJECT_SOURCE_DIR}/apps/examples/capsule.obj ${_fixture_objs}
          ${PROJECT_SOURCE_DIR}/tests/data/polygons/polygons.obj)
add_test(NAME check_cut_agrees_quaternius
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_seams.py --cut --seamgen $<TARGET_FILE:seamgen>
          --dir ${SEAMGEN_SHARED_DATA}/quaternius-cc0)
set_tests_properties(check_cut_agrees_quaternius PROPERTIES SKIP_RETURN_CODE 4)

# `seamgen-dataset` on the committed fixture meshes (tests/data/fixture, made
# by test_seams "[.fixture]"): expected counts per filter, every sample a
# valid walk, and the committed fixture shards (tests/data/fixture_dataset,
# read by the trainer's tests) still what the build gives.
add_test(NAME dataset_fixture_build
  COMMAND $<TARGET_FILE:seamgen-dataset> --manifest ${PROJECT_SOURCE_DIR}/tests/data/fixture/manifest.jsonl
          --out ${CMAKE_CURRENT_BINARY_DIR}/fixture_dataset --min-triangles 10 -q)
set_tests_properties(dataset_fixture_build PROPERTIES FIXTURES_SETUP dataset_fixture)
add_test(NAME dataset_fixture_check
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_dataset.py ${CMAKE_CURRENT_BINARY_DIR}/fixture_dataset
          --samples 22 --stat parts=28 --stat duplicates=2 --stat val=6 --stat dropped.too_small=1
          --stat dropped.closed_no_seam=1 --stat dropped.uv_area_tiny=1 --stat dropped.missing_uv=1
          --same-as ${PROJECT_SOURCE_DIR}/tests/data/fixture_dataset)
set_tests_properties(dataset_fixture_check PROPERTIES FIXTURES_REQUIRED dataset_fixture)

# The `seamgen` binary uses the public API only: its sources, and the apps/
# headers they include, include no seamgen header but seamgen.h, seamgen_c.h
# and seamgen_io.h, and it links no engine library directly.
get_target_property(_cli_sources seamgen SOURCES)
get_target_property(_cli_dir seamgen SOURCE_DIR)
get_target_property(_cli_links seamgen LINK_LIBRARIES)
string(REPLACE ";" "|" _cli_sources "${_cli_sources}")
string(REPLACE ";" "|" _cli_links "${_cli_links}")
add_test(NAME cli_public_headers_only
  COMMAND ${CMAKE_COMMAND} "-DSOURCES=${_cli_sources}" "-DSOURCE_DIR=${_cli_dir}"
          "-DPUBLIC=seamgen.h|seamgen_c.h|seamgen_io.h" "-DLINKS=${_cli_links}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_public_includes.cmake)
seamgen_add_test(test_cli_conventions SOURCES test_cli_conventions.cc)
add_dependencies(test_cli_conventions seamgen)

# The CLI's huge-page heap and read-only data on huge pages (apps/heap.cc),
# on their own; the latter on a file embedded twice in the test's read-only
# data (SEAMGEN_TEST_BLOB).
seamgen_add_test(test_heap SOURCES test_heap.cc ${PROJECT_SOURCE_DIR}/apps/heap.cc)
target_include_directories(test_heap PRIVATE ${PROJECT_SOURCE_DIR}/apps)
target_compile_definitions(test_heap PRIVATE SEAMGEN_TEST_BLOB="${PROJECT_SOURCE_DIR}/tests/data/golden/model.sgw")
set_source_files_properties(test_heap.cc PROPERTIES OBJECT_DEPENDS "${PROJECT_SOURCE_DIR}/tests/data/golden/model.sgw")
