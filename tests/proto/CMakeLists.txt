# Tests of the wire protocol codec (proto/): framing, request parsing and limits, the schema
# dialect, encoding round trips, the golden transcripts in proto/golden/, the agreement of
# proto/PROTOCOL.md with proto/methods/*.json, and the stdlib-only Python client.

find_package(GTest REQUIRED)
include(GoogleTest)

get_filename_component(RODS_PROTO_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../proto" ABSOLUTE)

add_executable(rods_proto_tests
  doc_check.cpp
  encode_test.cpp
  golden_test.cpp
  line_reader_test.cpp
  method_table_test.cpp
  protocol_doc_test.cpp
  request_test.cpp
  schema_test.cpp)
target_compile_definitions(rods_proto_tests PRIVATE RODS_PROTO_DIR="${RODS_PROTO_DIR}")
target_link_libraries(rods_proto_tests PRIVATE rods::proto GTest::gtest_main rods::build_flags)
# PRE_TEST: list the tests when ctest runs, not at build time (works under sanitizers too).
gtest_discover_tests(rods_proto_tests TEST_PREFIX "proto." DISCOVERY_MODE PRE_TEST
  DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 120)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME proto.python_client
           COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/test_rods_client.py")
  add_test(NAME proto.doc_tables_tool
           COMMAND Python3::Interpreter "${CMAKE_CURRENT_SOURCE_DIR}/test_doc_tables.py")
  set_tests_properties(proto.python_client proto.doc_tables_tool PROPERTIES
    ENVIRONMENT "RODS_PROTO_DIR=${RODS_PROTO_DIR};RODS_PROTO_PYTHON_DIR=${RODS_PROTO_DIR}/python"
    LABELS unit TIMEOUT 60)
endif()
