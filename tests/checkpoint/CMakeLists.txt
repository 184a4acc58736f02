# Checkpoint and exact restart: the format, the directory, fault injection (unit, fast), and
# runs through the real rodd: split runs, signals, wall-time limit, exit codes, a SIGKILL loop.
set(RODS_CHECKPOINT_TEST_DEFS
  RODD_PATH="$<TARGET_FILE:rodd>"
  RODS_CHECKPOINT_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures")

rods_add_gtest(NAME rods_checkpoint_tests
  SOURCES checkpoint_format_test.cpp checkpoint_store_test.cpp
  LABELS checkpoint unit
  LIBS rods::engine PkgConfig::XXHASH
  TIMEOUT 120)
target_compile_definitions(rods_checkpoint_tests PRIVATE ${RODS_CHECKPOINT_TEST_DEFS})

rods_add_gtest(NAME rods_checkpoint_e2e_tests
  SOURCES checkpoint_e2e_test.cpp
  LABELS checkpoint e2e
  LIBS rods::engine
  TIMEOUT 300)
target_compile_definitions(rods_checkpoint_e2e_tests PRIVATE ${RODS_CHECKPOINT_TEST_DEFS})
add_dependencies(rods_checkpoint_e2e_tests rodd)
