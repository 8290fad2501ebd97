# The single-binary CLI `seamgen`, on the public API alone (seamgen/seamgen.h,
# seamgen/seamgen_io.h; the test cli_public_headers_only checks its sources).
add_executable(seamgen
  seamgen.cc
  cmd_seams.cc
  cmd_info.cc
  cmd_cut.cc
  cmd_batch.cc
  cmd_eval.cc
  output.cc
  heap.cc
)
# The public API is linked in statically: the binary stands alone, with the
# default model embedded.
target_link_libraries(seamgen PRIVATE seamgen_api_objects seamgen_default_folds seamgen_options CLI11::CLI11
  nlohmann_json::nlohmann_json)
# Linked statically, as a position-independent executable (static PIE, so
# still at a random address): a process loads no shared library and runs no
# dynamic loader (libstdc++.so alone cost about 1 ms of every start, the
# loader and libc/libm another 0.7 ms). Not with the sanitizers, whose
# runtimes expect the shared ones.
if(NOT SEAMGEN_SANITIZE)
  target_link_options(seamgen PRIVATE -static-pie)
endif()
# The binary lands at the top of the build tree: build/seamgen.
set_target_properties(seamgen PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")

# `seamgen-dataset`: the training-data builder (run by
# trainer/data/build_dataset.py), a developer tool on the engine's internals.
add_executable(seamgen-dataset seamgen_dataset.cc)
target_link_libraries(seamgen-dataset PRIVATE seamgen_engine seamgen_options CLI11::CLI11 nlohmann_json::nlohmann_json TBB::tbb)
# Next to seamgen: build/seamgen-dataset.
set_target_properties(seamgen-dataset PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")

# `cmake --install BUILD` (and the .deb, cmake/SeamgenPackaging.cmake): the
# binary to bin/, its man pages to share/man/man1 (component seamgen_cli).
include(GNUInstallDirs)
install(TARGETS seamgen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT seamgen_cli)
# Man pages generated from the built binary's help by Debian's help2man
# (cmake/SeamgenManPages.cmake): seamgen.1 from `seamgen --help` and
# `--version`, seamgen-SUB.1 from `seamgen SUB --help` for each subcommand;
# gzipped as Debian ships them. Part of `all`; left out without help2man.
find_program(HELP2MAN_EXECUTABLE help2man)
find_program(GZIP_EXECUTABLE gzip)
if(HELP2MAN_EXECUTABLE AND GZIP_EXECUTABLE)
  set(_man_dir "${CMAKE_CURRENT_BINARY_DIR}/man")
  add_custom_command(
    OUTPUT "${_man_dir}/seamgen.1.gz"
    COMMAND ${CMAKE_COMMAND} -DSEAMGEN=$<TARGET_FILE:seamgen> -DHELP2MAN=${HELP2MAN_EXECUTABLE}
            -DGZIP=${GZIP_EXECUTABLE} -DOUT_DIR=${_man_dir} -DVERSION=${PROJECT_VERSION}
            -P "${PROJECT_SOURCE_DIR}/cmake/SeamgenManPages.cmake"
    DEPENDS seamgen "${PROJECT_SOURCE_DIR}/cmake/SeamgenManPages.cmake"
    COMMENT "Generating the seamgen man pages with help2man")
  add_custom_target(seamgen_man ALL DEPENDS "${_man_dir}/seamgen.1.gz")
  install(DIRECTORY "${_man_dir}/" DESTINATION ${CMAKE_INSTALL_MANDIR}/man1
    COMPONENT seamgen_cli FILES_MATCHING PATTERN "*.1.gz")
else()
  message(STATUS "seamgen: help2man (or gzip) not found: no man pages are built or installed "
                 "(apt-get install help2man, or bash cmake/install_deps.sh)")
endif()

# The Python package apps/python/seamgen/, when present at configure time
# (component seamgen_python), to where Debian's python3 finds it under the
# prefix of the install (decided at install time, so `cmake --install
# --prefix P` and cpack's /usr both get theirs): lib/python3/dist-packages
# under /usr (the .deb), lib/python3.X/dist-packages under /usr/local,
# lib/python3.X/site-packages under any other prefix (e.g. ~/.local, the user
# site); X of /usr/bin/python3 at configure time, else 11.
# -DSEAMGEN_PYTHON_DIR=DIR (relative to the prefix) overrides it.
if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/python/seamgen")
  set(_py_minor 11)
  if(EXISTS /usr/bin/python3)
    execute_process(COMMAND /usr/bin/python3 -c "import sys; print(sys.version_info[1])"
      OUTPUT_VARIABLE _py_out RESULT_VARIABLE _py_rc OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(_py_rc EQUAL 0 AND _py_out MATCHES "^[0-9]+$")
      set(_py_minor ${_py_out})
    endif()
  endif()
  set(SEAMGEN_PYTHON_DIR "" CACHE STRING
    "Where the Python package goes, relative to the install prefix (empty: by the prefix)")
  install(CODE "
    if(NOT \"${SEAMGEN_PYTHON_DIR}\" STREQUAL \"\")
      set(SEAMGEN_PY_DEST \"${SEAMGEN_PYTHON_DIR}\")
    elseif(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\")
      set(SEAMGEN_PY_DEST lib/python3/dist-packages)
    elseif(CMAKE_INSTALL_PREFIX STREQUAL \"/usr/local\")
      set(SEAMGEN_PY_DEST lib/python3.${_py_minor}/dist-packages)
    else()
      set(SEAMGEN_PY_DEST lib/python3.${_py_minor}/site-packages)
    endif()" COMPONENT seamgen_python)
  install(DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}/python/seamgen/"
    DESTINATION "\${SEAMGEN_PY_DEST}/seamgen" COMPONENT seamgen_python
    PATTERN "__pycache__" EXCLUDE PATTERN "*.pyc" EXCLUDE)
endif()
