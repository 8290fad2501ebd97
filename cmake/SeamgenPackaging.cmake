# The Debian package: `cd BUILD && cpack -G DEB` writes seamgen_VERSION_ARCH.deb
# with everything `cmake --install` installs, under /usr:
#   bin/seamgen, share/man/man1/seamgen*.1.gz            (seamgen_cli, apps/)
#   lib/libseamgen.so*, include/seamgen/, lib/cmake/seamgen/  (seamgen_dev, engine/)
#   lib/python3/dist-packages/seamgen/  (seamgen_python, when apps/python/seamgen exists)
# Included last by the top-level CMakeLists.txt; tests/install/deb_test.sh
# builds, unpacks and runs the package.

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME seamgen)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR seamgen)
# The project names no mail address; -DCPACK_PACKAGE_CONTACT="Name <mail>"
# for a package to publish.
if(NOT CPACK_PACKAGE_CONTACT)
  set(CPACK_PACKAGE_CONTACT "seamgen maintainers")
endif()
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "UV seams and atlases for low-poly meshes")

# The long description: README.md's first paragraph, Markdown backticks
# dropped (written to CPackConfig.cmake as is: CPACK_VERBATIM_VARIABLES).
file(READ "${PROJECT_SOURCE_DIR}/README.md" _readme)
string(REGEX REPLACE "^# [^\n]*\n+" "" _readme "${_readme}")
string(FIND "${_readme}" "\n\n" _end)
string(SUBSTRING "${_readme}" 0 ${_end} _description)
string(REPLACE "`" "" _description "${_description}")
set(CPACK_PACKAGE_DESCRIPTION "${_description}")
set(CPACK_VERBATIM_VARIABLES ON)
set_property(DIRECTORY "${PROJECT_SOURCE_DIR}" APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  "${PROJECT_SOURCE_DIR}/README.md")

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_STRIP_FILES ON)
# Depends from the library's shared libraries (libc6, libstdc++6, libgcc-s1;
# the seamgen binary is static; Highway is header-only here) by dpkg-shlibdeps,
# from dpkg-dev (build-essential pulls it in); by hand without it.
find_program(SEAMGEN_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(SEAMGEN_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
else()
  message(STATUS "seamgen: dpkg-shlibdeps not found (dpkg-dev): the .deb's Depends are the listed ones")
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "libc6, libstdc++6, libgcc-s1")
endif()
# The Python package (ctypes on libseamgen, numpy arrays) is an extra: its
# interpreter and numpy are recommended, not required.
if(EXISTS "${PROJECT_SOURCE_DIR}/apps/python/seamgen")
  set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-numpy")
endif()

# Installed-Size from the package's own files (CPack 3.25 counts a library
# once per symlink to it): cmake/deb_installed_size.cmake rewrites it.
find_program(SEAMGEN_DPKG_DEB dpkg-deb)
if(SEAMGEN_DPKG_DEB)
  set(CPACK_POST_BUILD_SCRIPTS "${PROJECT_SOURCE_DIR}/cmake/deb_installed_size.cmake")
endif()

# `cpack --config CPackSourceConfig.cmake`: the sources, less what
# .gitignore names (build folders, outputs, the dataset folder).
set(CPACK_SOURCE_GENERATOR TGZ)
set(CPACK_SOURCE_IGNORE_FILES "/\\.git/" "^${PROJECT_SOURCE_DIR}/(build[^/]*|out|data)/"
  "/__pycache__/" "\\.pyc$" "/node_modules/")

include(CPack)
