# Recording: the HDF5 record (engine/rods/recorder.hpp), read back with the C API (unit, fast,
# including SIGKILL in the middle of a write), then through the real rodd with h5py, the Python
# reader, pictures and the ParaView export (test_recording_e2e.py, label e2e).
rods_add_gtest(NAME rods_recording_tests
  SOURCES recorder_test.cpp
  LABELS recording unit
  LIBS rods::recorder ${HDF5_C_LIBRARIES}
  TIMEOUT 120)
target_include_directories(rods_recording_tests PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(rods_recording_tests PRIVATE ${HDF5_DEFINITIONS})

add_test(NAME recording_e2e
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_recording_e2e.py
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(recording_e2e PROPERTIES
  LABELS "recording;e2e" TIMEOUT 300
  ENVIRONMENT "RODD=$<TARGET_FILE:rodd>;PYTHONPATH=${CMAKE_SOURCE_DIR}/analysis")
