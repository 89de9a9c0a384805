cmake_minimum_required(VERSION 3.22)
# The command-line conventions every executable shares (sail/common/cli.h, docs/command_line.md):
#   EXE --help          exit 0, the usage line and the option list (with --version) on stdout;
#   EXE --version       exit 0, "NAME VERSION (git REVISION)" with VERSION the project's;
#   EXE --no-such-option=1  exit 2, the message naming the option (without the value), the usage
#                           and the --help hint on stderr.
# Invoked by ctest: cmake -DEXE=... -DNAME=... -DVERSION=... -P run_common_options.cmake
foreach(v EXE NAME VERSION)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "run_common_options.cmake needs -D${v}=...")
  endif()
endforeach()

function(run_tool)
  execute_process(COMMAND ${EXE} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
                  TIMEOUT 60)
  set(rc "${rc}" PARENT_SCOPE)
  set(out "${out}" PARENT_SCOPE)
  set(err "${err}" PARENT_SCOPE)
endfunction()

run_tool(--help)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NAME} --help: expected exit 0, got '${rc}'\n${out}${err}")
endif()
if(NOT out MATCHES "^usage: ${NAME} " OR NOT out MATCHES "--version" OR NOT out MATCHES "-h,--help")
  message(FATAL_ERROR "${NAME} --help: expected 'usage: ${NAME} ...' and the options on stdout:\n${out}")
endif()

run_tool(--version)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${NAME} --version: expected exit 0, got '${rc}'\n${out}${err}")
endif()
string(REPLACE "." "\\." _v "${VERSION}")
# The revision: `git describe --always --dirty` (a hash, or TAG-N-gHASH once tags exist, with
# -dirty for an edited tree), or "unknown" outside a git checkout.
if(NOT out MATCHES "^${NAME} ${_v} \\(git ([0-9A-Za-z._-]*[0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f][0-9a-f](-dirty)?|unknown)\\)\n$")
  message(FATAL_ERROR "${NAME} --version: expected '${NAME} ${VERSION} (git <hash>)', got:\n${out}${err}")
endif()

run_tool(--no-such-option=1)
if(NOT rc EQUAL 2)
  message(FATAL_ERROR "${NAME} --no-such-option=1: expected exit 2, got '${rc}'\n${out}${err}")
endif()
if(NOT err MATCHES "^${NAME}: error: unknown option '--no-such-option'\nusage: ${NAME} .*run '${NAME} --help' for all options\n$")
  message(FATAL_ERROR "${NAME} --no-such-option=1: expected the message, the usage and the hint on stderr, got:\n${err}")
endif()
