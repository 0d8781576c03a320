# Warnings for every rotorsweep target; the build is kept free of them. A warning in the project's
# own code (not in third-party headers, which are included as system headers) fails the build, as
# it does in CI (`make test`); -DRS_WERROR=OFF for a compiler newer than the one CI uses.
option(RS_WERROR "Treat warnings in rotorsweep's own code as errors" ON)
add_library(rs_warnings INTERFACE)
target_compile_options(rs_warnings INTERFACE -Wall -Wextra -Wpedantic $<$<BOOL:${RS_WERROR}>:-Werror>)

# rs_library(NAME SOURCES... [PUBLIC_LINK ...] [PRIVATE_LINK ...])
# One static library per folder; include paths are rooted at the repository top so headers read
# as "core/aero/blade_element.h".
function(rs_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_LINK;PRIVATE_LINK" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LINK} PRIVATE rs_warnings ${ARG_PRIVATE_LINK})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()

# rs_test(NAME SOURCES... LINK ... [LABELS ...]): one Catch2 executable, registered with ctest.
function(rs_test name)
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LINK;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LINK} Catch2::Catch2WithMain rs_warnings)
  target_compile_definitions(${name} PRIVATE
    RS_SOURCE_DIR="${PROJECT_SOURCE_DIR}" RS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} --order rand --rng-seed 1)
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 300)
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# rs_python_test(NAME SOURCES ... [LINK ...] SCRIPT_VAR VAR SCRIPT path.py WHAT "h5py")
# A Catch2 test that runs a Python cross-check script with RS_PYTHON (passed as the RS_PYTHON and
# VAR compile definitions). Without an interpreter that imports what the script needs, a test of
# the same name that ctest reports as Skipped, so the gap stays visible.
function(rs_python_test name)
  cmake_parse_arguments(ARG "" "SCRIPT_VAR;SCRIPT;WHAT" "SOURCES;LINK" ${ARGN})
  if(RS_PYTHON)
    rs_test(${name} SOURCES ${ARG_SOURCES} LINK ${ARG_LINK})
    target_compile_definitions(${name} PRIVATE
      RS_PYTHON="${RS_PYTHON}" ${ARG_SCRIPT_VAR}="${ARG_SCRIPT}")
  else()
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo
             "SKIPPED: no python3 with ${ARG_WHAT} (configure with -DRS_PYTHON=/path/to/python3)")
    set_tests_properties(${name} PROPERTIES SKIP_REGULAR_EXPRESSION "SKIPPED")
  endif()
endfunction()
