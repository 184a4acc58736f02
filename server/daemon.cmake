# rods_daemon: the TCP daemon of rodd (DAEMON.md): Asio acceptor and sessions, the request
# handler, the simulation thread, the command journal, endpoint and token files. A library of
# its own so the server tests and the fuzz target drive its pieces directly.
find_package(Boost 1.74 REQUIRED)  # Asio is header-only in 1.74 (Boost.System is header-only too)
add_library(rods_daemon STATIC
  checkpoint_writer.cpp
  daemon_command.cpp
  endpoint.cpp
  journal.cpp
  param_json.cpp
  pending_changes.cpp
  request_handler.cpp
  session.cpp
  sim_runner.cpp
  tcp_server.cpp)
add_library(rods::daemon ALIAS rods_daemon)
target_include_directories(rods_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rods_daemon
  PUBLIC rods::server rods::proto Boost::headers spdlog::spdlog Threads::Threads
  PRIVATE rods::build_flags CLI11::CLI11)
# Asio's headers use no deprecated interfaces here; keep them quiet about their own internals.
target_compile_definitions(rods_daemon PUBLIC BOOST_ASIO_NO_DEPRECATED)
target_link_libraries(rodd PRIVATE rods::daemon)
