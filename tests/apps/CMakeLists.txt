seamgen_add_test(test_cli SOURCES test_cli.cc LIBS nlohmann_json::nlohmann_json)
add_dependencies(test_cli seamgen)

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
