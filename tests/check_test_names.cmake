# ctest guard: catch_discover_tests turns every TEST_CASE name into a ctest test name, and ctest
# splits such names at ';' — the halves then "pass" without running anything. This script runs
# each suite with --list-test-names-only and fails on any name ctest cannot hold.
# Usage: cmake -DSUITES=<exe1>|<exe2>|... -P check_test_names.cmake
string(REPLACE "|" ";" suites "${SUITES}")
set(bad "")
foreach(exe IN LISTS suites)
  execute_process(COMMAND ${exe} --list-test-names-only OUTPUT_VARIABLE names RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 AND rc LESS 0)
    message(FATAL_ERROR "${exe} --list-test-names-only failed: ${rc}")
  endif()
  # Split lines without letting ';' inside names become separators: escape them first.
  string(REPLACE ";" "<SEMICOLON>" names "${names}")
  string(REPLACE "\n" ";" lines "${names}")
  foreach(line IN LISTS lines)
    if(line MATCHES "<SEMICOLON>|\\[|\\]")
      string(REPLACE "<SEMICOLON>" ";" line "${line}")
      string(APPEND bad "\n  ${exe}: ${line}")
    endif()
  endforeach()
endforeach()
if(bad)
  message(FATAL_ERROR "test names ctest would split or mangle (';', '[' or ']'):${bad}")
endif()
message(STATUS "all test names are ctest-safe")
