# The seamgen Blender add-on (apps/blender/seamgen_unwrap), tested inside
# Blender headless: test_unwrap.py unwraps primitives and the bundled
# capsule with the freshly built seamgen and checks the UVs, the seam marks,
# the atlas by `seamgen eval`, the error reports and the keep/forbid options.
# Blender comes from Debian (`bash cmake/install_deps.sh --tests`).
find_program(BLENDER_EXECUTABLE blender)
if(BLENDER_EXECUTABLE)
  # --python-exit-code 1: an uncaught error in the script fails the test too.
  add_test(NAME blender_addon
    COMMAND ${BLENDER_EXECUTABLE} -b --factory-startup -noaudio --python-exit-code 1
            --python ${CMAKE_CURRENT_SOURCE_DIR}/test_unwrap.py
            -- --seamgen $<TARGET_FILE:seamgen> --addon-dir ${PROJECT_SOURCE_DIR}/apps/blender)
  # A few seconds on two cores; the margin is for a loaded machine.
  set_tests_properties(blender_addon PROPERTIES TIMEOUT 300 LABELS blender)
else()
  message(STATUS "Blender not found: the Blender add-on tests (tests/blender) are not registered "
                 "(install it with `bash cmake/install_deps.sh --tests`)")
endif()
