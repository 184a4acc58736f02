#include "record_segment.hpp"

#include <spdlog/spdlog.h>

namespace rods::server {

std::unique_ptr<Recorder> open_record_segment(const std::string& data_dir, const std::string& restart_from,
                                              double flush_every_s, const World& world,
                                              const std::string& cursor) {
  RecorderOptions options;
  options.dir = data_dir;
  options.restart_from = restart_from;
  options.flush_every_s = flush_every_s;
  auto recorder = std::make_unique<Recorder>(options, world, cursor);
  for (const std::string& path : recorder->recovered()) {
    spdlog::warn("{} was left open by a killed writer: marked closed (the reader keeps its rows up "
                 "to the step the next segment starts from)", path);
  }
  for (const Recorder::SetAside& damaged : recorder->set_aside()) {
    spdlog::error("{} is damaged and cannot be read ({}): moved to {}; its rows are lost, the run "
                  "goes on in a new segment", damaged.path, damaged.why, damaged.moved_to);
  }
  spdlog::info("recording to {} (segment {}, from step {})", recorder->path(), recorder->segment(),
               world.state().step);
  return recorder;
}

}  // namespace rods::server
