// The recorder's segment file (rods/recorder.hpp): which segments a data directory holds, what
// is done with earlier ones a killed writer left open or a disk left damaged, and the creation
// of the next segment with the layout of recorder_layout.hpp, up to its switch to SWMR mode.
// After that the file only grows by rows, which recorder.cpp buffers and writes in blocks.
#pragma once

#include <string>
#include <vector>

#include "h5_file.hpp"
#include "recorder_buffers.hpp"
#include "rods/recorder.hpp"

namespace rods::recorder_detail {

// The open segment and what its creation did to the earlier ones.
struct SegmentFile {
  h5::File file;
  int index = 0;                                // k of run-<k>.h5
  std::vector<std::string> recovered;           // earlier segments whose "open" mark was cleared
  std::vector<Recorder::SetAside> set_aside;    // earlier segments moved to DIR/damaged/
};

// Recovers the earlier segments of `options.dir` and creates the next one for the run at
// `world`'s step boundary: the H5MD header, the segment's attributes, the parameters, and every
// time-dependent dataset, each handed to its buffer in `buffers` (with the field widths). The
// file is in SWMR mode and flushed under its final name when this returns. Throws h5::Error, or
// RecorderError when a damaged earlier segment cannot be moved aside.
void create_segment(const RecorderOptions& options, const World& world, SegmentFile& segment,
                    SegmentBuffers& buffers);

}  // namespace rods::recorder_detail
