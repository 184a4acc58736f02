add_executable(rodd
  rodd_main.cpp
  batch_runner.cpp)
target_link_libraries(rodd PRIVATE rods::engine rods::build_flags spdlog::spdlog CLI11::CLI11)
