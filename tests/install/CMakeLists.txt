# The Debian package (cmake/SeamgenPackaging.cmake) end to end: deb_test.sh
# runs `cpack -G DEB` into a temporary folder, checks its Depends and
# contents, unpacks it with `dpkg-deb -x` and runs the unpacked binary and
# man page; nothing is installed on the machine and nothing is left in the
# source tree. Needs dpkg-deb (Debian); left out without it.
find_program(DPKG_DEB_EXECUTABLE dpkg-deb)
if(NOT DPKG_DEB_EXECUTABLE)
  message(STATUS "dpkg-deb not found: the .deb test (tests/install) is not registered")
  return()
endif()
if(TARGET seamgen_man)
  set(_man 1)
else()
  set(_man 0)
endif()
if(EXISTS "${PROJECT_SOURCE_DIR}/apps/python/seamgen")
  set(_python 1)
else()
  set(_python 0)
endif()
add_test(NAME install_deb
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/deb_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
          ${CMAKE_CPACK_COMMAND} ${PROJECT_VERSION} ${_man} ${_python})
# About 10 s on two cores (cpack strips and compresses ~30 MB); the margin is
# for a loaded machine.
set_tests_properties(install_deb PROPERTIES TIMEOUT 300 LABELS install)

# `cmake --install --prefix` a user prefix (as ~/.local): the Python package
# lands in its user site and imports from there (user_prefix_test.sh).
if(_python AND EXISTS /usr/bin/python3)
  add_test(NAME install_user_prefix
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/user_prefix_test.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(install_user_prefix PROPERTIES TIMEOUT 120 LABELS install)
endif()
