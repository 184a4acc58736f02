# The server's code as a library, so tests can drive the batch runner and its pieces directly.
add_library(rods_server STATIC
  autosaver.cpp
  batch_command.cpp
  batch_runner.cpp
  data_dir.cpp
  fresh_world.cpp
  record_segment.cpp
  schedule.cpp
  signals.cpp)
add_library(rods::server ALIAS rods_server)
target_include_directories(rods_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rods_server
  PUBLIC rods::engine rods::recorder spdlog::spdlog
  PRIVATE rods::build_flags)
find_package(Threads REQUIRED)
target_link_libraries(rods_server PUBLIC Threads::Threads)

add_executable(rodd rodd_main.cpp)
target_link_libraries(rodd PRIVATE rods::server rods::build_flags CLI11::CLI11)

include(${CMAKE_CURRENT_SOURCE_DIR}/daemon.cmake)  # the TCP daemon (rods::daemon) linked into rodd
