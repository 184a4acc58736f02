# Test suites, one folder per area. Labels: `unit` (fast), `physics` (MODEL.md §10 checks that
# need a filled channel; slower), `e2e` (through the real binaries). CI runs all of them.
find_package(GTest REQUIRED)
include(GoogleTest)

# rods_add_gtest(NAME name SOURCES ... [LABELS ...] [LIBS ...] [TIMEOUT s] [WHOLE])
# Each TEST becomes its own ctest entry, except with WHOLE: then the binary is one ctest entry,
# for suites whose tests share one expensive run (a static fixture would be recomputed in every
# process otherwise).
function(rods_add_gtest)
  cmake_parse_arguments(T "WHOLE" "NAME;TIMEOUT" "SOURCES;LABELS;LIBS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE GTest::gtest_main rods::build_flags ${T_LIBS})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  if(T_WHOLE)
    add_test(NAME ${T_NAME} COMMAND ${T_NAME})
    set_tests_properties(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT})
  else()
    gtest_discover_tests(${T_NAME} PROPERTIES LABELS "${T_LABELS}" TIMEOUT ${T_TIMEOUT}
      DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

set(RODS_TEST_AREAS engine physics checkpoint proto server e2e slurm recording CACHE STRING
  "test folders to build (a subset speeds up work on one area)")
foreach(area ${RODS_TEST_AREAS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
if(EXISTS ${CMAKE_SOURCE_DIR}/analysis/tests)
  add_test(NAME analysis_python
    COMMAND /usr/bin/python3 -m unittest discover -s analysis/tests -t analysis
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  # The end-to-end tests (test_study_e2e, test_scan_e2e) run this build's rodd.
  set_tests_properties(analysis_python PROPERTIES LABELS unit TIMEOUT 300
    ENVIRONMENT "RODD=$<TARGET_FILE:rodd>")
endif()
