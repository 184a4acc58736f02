# Test suites, one folder per area. Labels: `unit` (fast), `physics` (MODEL.md §10 checks that
# need a filled channel; slower), `e2e` (through the real binaries). CI runs all of them.
#
# One namespace convention: a test sits in the namespace of the code it tests (rods, rods::proto,
# rods::server, rods::client; tests of the binaries in rods), inside an anonymous namespace; every
# helper is in rods::testing: tests/support/ for what several areas share (temporary
# directories, child processes, rodd and rodctl as processes, small colonies), an area's own
# header (e2e_support.hpp, handler_support.hpp, ...) for the rest.
find_package(GTest REQUIRED)
include(GoogleTest)

# rods_add_gtest(NAME name SOURCES ... [LABELS ...] [LIBS ...] [TIMEOUT s] [WHOLE])
# Each TEST becomes its own ctest entry, except with WHOLE: then the binary is one ctest entry,
# for suites whose tests share one expensive run (a static fixture would be recomputed in every
# process otherwise).
function(rods_add_gtest)
  cmake_parse_arguments(T "WHOLE" "NAME;TIMEOUT" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES} ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/support/team_always.cpp)
  target_link_libraries(${T_NAME} PRIVATE GTest::gtest_main rods::build_flags ${T_LIBS})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  if(T_WHOLE)
    add_test(NAME ${T_NAME} COMMAND ${T_NAME})
    set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  else()
    # PROPERTIES is one flat key/value list that GoogleTest's scripts split more than once, so a
    # list value such as "unit;server" cannot pass through it (only "unit" arrived). The labels
    # are set by an include file of our own, run by ctest after the discovered tests were added
    # (they are in ${T_NAME}_TESTS then).
    gtest_discover_tests(${T_NAME} PROPERTIES TIMEOUT ${T_TIMEOUT} DISCOVERY_TIMEOUT 60)
    set(labels_script "${CMAKE_CURRENT_BINARY_DIR}/${T_NAME}_labels.cmake")
    file(WRITE "${labels_script}"
      "if(${T_NAME}_TESTS)\n"
      "  set_tests_properties(\${${T_NAME}_TESTS} PROPERTIES LABELS \"${T_LABELS}\")\n"
      "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${labels_script}")
  endif()
endfunction()

set(RODS_TEST_AREAS engine physics checkpoint proto server client e2e slurm recording CACHE STRING
  "test folders to build (a subset speeds up work on one area)")
# A build directory configured before tests/client existed keeps the old default in its cache.
if(RODS_TEST_AREAS STREQUAL "engine;physics;checkpoint;proto;server;e2e;slurm;recording")
  set(RODS_TEST_AREAS engine physics checkpoint proto server client e2e slurm recording CACHE STRING
    "test folders to build (a subset speeds up work on one area)" FORCE)
endif()
foreach(area ${RODS_TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
# Every label of a suite reaches its tests: `ctest -L server` must list the handler's unit tests,
# labelled "unit;server" (issue 14 item 32: only the first label used to arrive).
add_test(NAME ctest_labels_reach_every_test
  COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${CMAKE_BINARY_DIR} -N -L "^server$" -R "^RequestHandler\\.")
set_tests_properties(ctest_labels_reach_every_test PROPERTIES LABELS unit TIMEOUT 60
  PASS_REGULAR_EXPRESSION "Total Tests: [1-9]")

# deploy/setup.sh installs what the tests and the documented recipes need (clang, systemd, ffmpeg).
add_test(NAME deploy_setup_packages COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/setup_packages_test.py)
set_tests_properties(deploy_setup_packages PROPERTIES LABELS unit TIMEOUT 60)

if(EXISTS ${CMAKE_SOURCE_DIR}/analysis/tests)
  add_test(NAME analysis_python
    COMMAND /usr/bin/python3 -m unittest discover -s analysis/tests -t analysis
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  # The end-to-end tests (test_study_e2e, test_scan_e2e) run this build's rodd.
  set_tests_properties(analysis_python PROPERTIES LABELS unit TIMEOUT 300
    ENVIRONMENT "RODD=$<TARGET_FILE:rodd>")
endif()
