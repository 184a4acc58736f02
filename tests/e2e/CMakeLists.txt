# End-to-end tests through the real rodd and rodctl: loopback, ephemeral ports, temporary data
# directories, bounded waits (e2e_support.hpp).
set(RODS_E2E_DEFS RODD_PATH="$<TARGET_FILE:rodd>" RODCTL_PATH="$<TARGET_FILE:rodctl>"
    RODS_GOLDEN_DIR="${CMAKE_SOURCE_DIR}/proto/golden" RODS_BUILD_ID="${RODS_BUILD_ID}")
rods_add_gtest(NAME rods_daemon_e2e_tests
  SOURCES daemon_core_test.cpp daemon_steering_test.cpp daemon_robustness_test.cpp
          daemon_hardening_test.cpp command_line_test.cpp
  LABELS e2e
  LIBS nlohmann_json::nlohmann_json Threads::Threads
  TIMEOUT 240)
target_compile_definitions(rods_daemon_e2e_tests PRIVATE ${RODS_E2E_DEFS})
add_dependencies(rods_daemon_e2e_tests rodd rodctl)
