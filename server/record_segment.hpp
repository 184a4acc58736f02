// A new segment of the run's HDF5 record (rods/recorder.hpp), opened the same way by batch and
// daemon: earlier segments left open by a killed writer are marked closed, damaged ones moved
// aside, and each is reported.
#pragma once

#include <memory>
#include <string>

#include "rods/recorder.hpp"
#include "rods/world.hpp"

namespace rods::server {

// Opens the segment that starts at `world`'s step boundary, with the cadences of `cursor` (the
// checkpoint's recorder cursor, "" for a fresh run). Throws RecorderError.
std::unique_ptr<Recorder> open_record_segment(const std::string& data_dir, const std::string& restart_from,
                                              double flush_every_s, const World& world,
                                              const std::string& cursor);

}  // namespace rods::server
