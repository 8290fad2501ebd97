# Writes seamgen's man pages from the built binary's own help (run at build
# time by apps/CMakeLists.txt, `cmake -P`):
#   seamgen.1.gz          `seamgen --help` and `seamgen --version`
#   seamgen-SUB.1.gz      `seamgen SUB --help`, one page per subcommand
#                         listed under "Subcommands:" in `seamgen --help`
# Variables: SEAMGEN (the binary), HELP2MAN, GZIP, OUT_DIR, VERSION.
foreach(_var SEAMGEN HELP2MAN GZIP OUT_DIR VERSION)
  if(NOT DEFINED ${_var})
    message(FATAL_ERROR "SeamgenManPages.cmake: ${_var} not set")
  endif()
endforeach()

get_filename_component(_bin_dir "${SEAMGEN}" DIRECTORY)
get_filename_component(_bin_name "${SEAMGEN}" NAME)

# Runs `seamgen ARGS...`; its stdout in OUT_VAR, failing on a non-zero exit.
function(_seamgen_help out_var)
  execute_process(COMMAND "${SEAMGEN}" ${ARGN}
    OUTPUT_VARIABLE _out ERROR_VARIABLE _err RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "`seamgen ${ARGN}` failed (${_rc}): ${_err}")
  endif()
  set(${out_var} "${_out}" PARENT_SCOPE)
endfunction()

# The first line of a help text, up to its first ": ", " (" or "; ": the
# short description of the NAME section.
function(_short_description out_var text)
  string(REGEX REPLACE "\n.*" "" _line "${text}")
  string(REGEX REPLACE "^seamgen: " "" _line "${_line}")
  string(REGEX REPLACE "(: | \\(|; ).*" "" _line "${_line}")
  set(${out_var} "${_line}" PARENT_SCOPE)
endfunction()

_seamgen_help(_main_help --help)
_short_description(_main_name "${_main_help}")
string(REGEX REPLACE ".*\nSubcommands:\n" "" _sub_block "${_main_help}")
string(REGEX MATCHALL "(^|\n)  [a-z][a-z0-9-]*" _sub_lines "${_sub_block}")
set(_subs "")
foreach(_line IN LISTS _sub_lines)
  string(STRIP "${_line}" _sub)
  if(NOT _sub STREQUAL "help")
    list(APPEND _subs "${_sub}")
  endif()
endforeach()
if(NOT _subs)
  message(FATAL_ERROR "no subcommands found in `seamgen --help`")
endif()

file(REMOVE_RECURSE "${OUT_DIR}")
file(MAKE_DIRECTORY "${OUT_DIR}")

# help2man runs the binary as ./seamgen from its folder (it goes through the
# shell, so the build path never has to be quoted); -S fixes the footer to
# "seamgen VERSION" (the --version line also names the embedded model).
function(_help2man page name include)
  execute_process(COMMAND "${HELP2MAN}" --no-info --section=1 "--source=seamgen ${VERSION}"
      "--name=${name}" "--include=${include}" "--output=${OUT_DIR}/${page}.1" ${ARGN} "./${_bin_name}"
    WORKING_DIRECTORY "${_bin_dir}" RESULT_VARIABLE _rc ERROR_VARIABLE _err)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "help2man failed for ${page}.1 (${_rc}): ${_err}")
  endif()
  execute_process(COMMAND "${GZIP}" -9nf "${OUT_DIR}/${page}.1" RESULT_VARIABLE _rc)
  if(NOT _rc EQUAL 0)
    message(FATAL_ERROR "gzip failed for ${page}.1")
  endif()
endfunction()

foreach(_sub IN LISTS _subs)
  _seamgen_help(_sub_help ${_sub} --help)
  _short_description(_sub_name "${_sub_help}")
  file(WRITE "${OUT_DIR}/seamgen-${_sub}.h2m" "[SEE ALSO]\n.BR seamgen (1)\n")
  _help2man(seamgen-${_sub} "${_sub_name}" "${OUT_DIR}/seamgen-${_sub}.h2m"
    "--help-option=${_sub} --help" "--version-string=seamgen-${_sub} ${VERSION}")
endforeach()
# The main page last: it is the build rule's output, so a failure above
# leaves none and the rule runs again.
set(_see_also "")
foreach(_sub IN LISTS _subs)
  list(APPEND _see_also ".BR seamgen\\-${_sub} (1)")
endforeach()
list(JOIN _see_also ",\n" _see_also)
file(WRITE "${OUT_DIR}/seamgen.h2m"
  "[SUBCOMMANDS]\nEvery subcommand has its own page with all its options and defaults,\n"
  "the same as \\fBseamgen\\fR \\fISUBCOMMAND\\fR \\fB\\-\\-help\\fR.\n"
  "[SEE ALSO]\n${_see_also}\n")
_help2man(seamgen "${_main_name}" "${OUT_DIR}/seamgen.h2m")
file(REMOVE "${OUT_DIR}/seamgen.h2m")
foreach(_sub IN LISTS _subs)
  file(REMOVE "${OUT_DIR}/seamgen-${_sub}.h2m")
endforeach()
