# uvms_check_generated_includes(): only the bus layer includes the generated LCM headers.
#
# The generated message headers (uvms/<name>_t.hpp, lcmtypes/) are included by common/bus
# (which builds and reads every message the processes exchange), by the generated code itself
# (in the build tree) and by the tests. No other source (plant_sim/, vehicle_ctrl/, tools/,
# bench/, common/ outside common/bus; test/ directories excepted) includes one: code that needs
# a message type gets it through a uvms/bus/*.h header. A violation names the file and the line.
#
# Two ways to run it:
#   include(check_generated_includes)                     # at configure time (CMakeLists.txt)
#   uvms_check_generated_includes(DIRS ${UVMS_GENERATED_INCLUDE_CHECK_DIRS})
#   cmake -DUVMS_SOURCE_DIR=<top> -P cmake/check_generated_includes.cmake   # a ctest (script)

# Lists in `out` every "<file>:<line>: <include>" under `dirs` (relative to `root`).
function(_uvms_generated_include_violations root dirs out)
  set(result "")
  foreach(d ${dirs})
    file(GLOB_RECURSE files "${root}/${d}/*.cc" "${root}/${d}/*.cpp" "${root}/${d}/*.h"
         "${root}/${d}/*.hpp")
    list(SORT files)
    foreach(f ${files})
      file(RELATIVE_PATH rel "${root}" "${f}")
      if(rel MATCHES "(^|/)test/")
        continue()
      endif()
      file(READ "${f}" rest)
      set(line 1)
      set(more 1)  # (a variable, not TRUE: script mode runs without the policies that know it)
      while(more)
        string(REGEX MATCH "#[ \t]*include[ \t]*[\"<]uvms/[a-z0-9_]*_t\\.hpp[\">]" hit "${rest}")
        if(hit STREQUAL "")
          set(more 0)
        else()
          string(FIND "${rest}" "${hit}" pos)
          string(SUBSTRING "${rest}" 0 ${pos} before)
          string(REGEX MATCHALL "\n" newlines "${before}")
          list(LENGTH newlines n)
          math(EXPR line "${line} + ${n}")
          list(APPEND result "${rel}:${line}: ${hit}")
          string(LENGTH "${hit}" len)
          math(EXPR cut "${pos} + ${len}")
          string(SUBSTRING "${rest}" ${cut} -1 rest)
        endif()
      endwhile()
    endforeach()
  endforeach()
  set(${out} "${result}" PARENT_SCOPE)
endfunction()

function(_uvms_generated_include_report violations)
  set(text "")
  foreach(v ${violations})
    string(APPEND text "\n  ${v}")
  endforeach()
  message(FATAL_ERROR
    "Generated LCM header included outside common/bus:${text}\n"
    "Only common/bus (and the generated code and the tests) includes uvms/*_t.hpp. Build or read the message with a helper in common/bus "
    "(uvms/bus/*_messages.h, events.h) and include that instead "
    "(cmake/check_generated_includes.cmake).")
endfunction()

# Fails the configuration if a source under one of `DIRS` (relative to the top source
# directory, test/ directories excepted) includes a generated LCM header.
function(uvms_check_generated_includes)
  cmake_parse_arguments(ARG "" "" "DIRS" ${ARGN})
  _uvms_generated_include_violations("${CMAKE_SOURCE_DIR}" "${ARG_DIRS}" violations)
  if(violations)
    _uvms_generated_include_report("${violations}")
  endif()
endfunction()

# Every source directory but common/bus (and test/, lcmtypes/, cmake/, docs/).
set(UVMS_GENERATED_INCLUDE_CHECK_DIRS plant_sim vehicle_ctrl tools bench common/src common/include
    common/config common/replay common/acomms)

# Script mode (the ctest): cmake -DUVMS_SOURCE_DIR=... -P this file.
if(CMAKE_SCRIPT_MODE_FILE STREQUAL CMAKE_CURRENT_LIST_FILE)
  cmake_minimum_required(VERSION 3.16)
  if(NOT UVMS_SOURCE_DIR)
    message(FATAL_ERROR "usage: cmake -DUVMS_SOURCE_DIR=<top source dir> -P ${CMAKE_CURRENT_LIST_FILE}")
  endif()
  _uvms_generated_include_violations("${UVMS_SOURCE_DIR}" "${UVMS_GENERATED_INCLUDE_CHECK_DIRS}"
                                     violations)
  if(violations)
    _uvms_generated_include_report("${violations}")
  endif()
  message(STATUS "generated LCM headers: included by common/bus only (${UVMS_GENERATED_INCLUDE_CHECK_DIRS} clean)")
endif()
