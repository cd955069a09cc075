# Fails when a ctest entry of aerograsp_tests would run no test case, or a test case has no
# entry. Run by ctest as `ctest.every_entry_runs_a_test_case`:
#   cmake -D CTEST_COMMAND=<ctest> -D BUILD_DIR=<build dir> -D TEST_EXECUTABLE=<aerograsp_tests>
#         -P tests/cpp/check_discovery.cmake
# For each entry the registered command is re-run with --list-test-names-only appended: Catch2
# then lists the test cases the entry's filter selects, which must be exactly the entry's own
# name. Every entry must also carry `--warn NoTests`, so that an entry that matches nothing
# fails when it runs instead of reporting "No tests ran" as passed.
cmake_minimum_required(VERSION 3.19)  # string(JSON)

foreach(var CTEST_COMMAND BUILD_DIR TEST_EXECUTABLE)
    if(NOT DEFINED ${var})
        message(FATAL_ERROR "check_discovery: -D ${var}=... is required")
    endif()
endforeach()

execute_process(COMMAND "${CTEST_COMMAND}" --show-only=json-v1
    WORKING_DIRECTORY "${BUILD_DIR}"
    OUTPUT_VARIABLE registry RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
    message(FATAL_ERROR "check_discovery: ctest --show-only=json-v1 failed (${rc})")
endif()

execute_process(COMMAND "${TEST_EXECUTABLE}" --list-test-names-only
    OUTPUT_VARIABLE all_names OUTPUT_STRIP_TRAILING_WHITESPACE)
string(REPLACE "\n" ";" all_names "${all_names}")
list(FILTER all_names EXCLUDE REGEX "^$")

set(failures "")
set(registered "")
string(JSON test_count LENGTH "${registry}" tests)
math(EXPR last "${test_count} - 1")
foreach(i RANGE ${last})
    string(JSON name GET "${registry}" tests ${i} name)
    string(JSON has_command ERROR_VARIABLE no_command GET "${registry}" tests ${i} command)
    if(no_command)
        continue()
    endif()
    string(JSON argc LENGTH "${registry}" tests ${i} command)
    string(JSON exe GET "${registry}" tests ${i} command 0)
    get_filename_component(exe_name "${exe}" NAME_WE)
    if(NOT exe_name STREQUAL "aerograsp_tests")
        continue()
    endif()
    set(args "")
    math(EXPR last_arg "${argc} - 1")
    foreach(j RANGE 1 ${last_arg})
        string(JSON arg GET "${registry}" tests ${i} command ${j})
        list(APPEND args "${arg}")
    endforeach()
    if(NOT "--warn" IN_LIST args OR NOT "NoTests" IN_LIST args)
        string(APPEND failures "  '${name}': registered without --warn NoTests\n")
    endif()
    execute_process(COMMAND "${exe}" ${args} --list-test-names-only
        OUTPUT_VARIABLE selected OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(NOT selected STREQUAL name)
        string(REPLACE "\n" " | " selected "${selected}")
        string(APPEND failures "  '${name}': its command selects [${selected}]\n")
    endif()
    list(APPEND registered "${name}")
endforeach()

foreach(name IN LISTS all_names)
    if(NOT name IN_LIST registered)
        string(APPEND failures "  test case '${name}' has no ctest entry\n")
    endif()
endforeach()
list(LENGTH registered n_registered)
list(LENGTH all_names n_cases)
if(failures)
    message(FATAL_ERROR "check_discovery: ${n_registered} entries, ${n_cases} test cases:\n${failures}")
endif()
message(STATUS "check_discovery: ${n_registered} entries, each runs its own test case; ${n_cases} test cases")
