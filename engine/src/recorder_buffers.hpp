// The recorder's buffers (rods/recorder.hpp): rows kept in memory between two blocks, each with
// the dataset it is appended to. A block writes the values of a family first and its shared
// `step` last (TimeAxis::write), so a reader that trusts the shortest dataset of a family never
// sees a row whose values are missing.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "h5_file.hpp"
#include "recorder_layout.hpp"

namespace rods::recorder_detail {

using h5::Handle;
using h5::RowDataset;

// The step and time of a family of elements, shared by hard links.
struct TimeAxis {
  RowDataset step, time;
  std::string owner;                 // the group holding the real datasets
  std::vector<std::int64_t> steps;   // buffered
  std::vector<double> times;

  void create(hid_t file, const std::string& group) {
    owner = group;
    Handle g(h5::check(H5Gopen2(file, group.c_str(), H5P_DEFAULT), "open " + group), H5Gclose);
    step = RowDataset(g.get(), "step", H5T_NATIVE_INT64, {}, false, kSampleChunk, &kNoStep);
    time = RowDataset(g.get(), "time", H5T_NATIVE_DOUBLE, {}, false, kSampleChunk, &kNaN);
    h5::set_attribute(time.id(), "unit", std::string_view("time"));
  }
  void link(hid_t file, const std::string& group) const {
    h5::hard_link(file, owner + "/step", file, group + "/step");
    h5::hard_link(file, owner + "/time", file, group + "/time");
  }
  void push(std::int64_t s, double t) {
    steps.push_back(s);
    times.push_back(t);
  }
  std::size_t buffered() const { return steps.size(); }
  // Time first, step last: `step` is what readers count rows by.
  void write() {
    const hsize_t n = steps.size();
    time.append(std::span<const double>(times), n, 1);
    step.append(std::span<const std::int64_t>(steps), n, 1);
    steps.clear();
    times.clear();
  }
};

struct SeriesBuffer {
  RowDataset dataset;
  std::vector<double> values;
};
struct CountBuffer {
  RowDataset dataset;
  std::vector<std::int64_t> values;
};

// One snapshot frame in memory: per-rod columns, interleaved components.
struct Frame {
  std::int64_t step = 0;
  double time = 0.0;
  std::size_t n = 0;
  std::vector<std::int64_t> id, parent_id;
  std::array<std::vector<double>, kRodColumns.size()> columns;
};

// Every row a block writes, by family, each beside the datasets it is appended to
// (recorder_file.cpp creates those; recorder.cpp fills and writes the rows).
struct SegmentBuffers {
  // Observables, every sample (kCounts, kScalars).
  TimeAxis sample_axis;
  std::array<CountBuffer, kCounts.size()> counts;
  std::array<SeriesBuffer, kScalars.size()> scalars;

  // Fields, on their own cadence.
  TimeAxis field_axis;
  std::array<SeriesBuffer, 3> grid;        // xx, zz, xz: rows of nz × nx
  std::array<SeriesBuffer, 2> profile;     // vz, vx: rows of bins
  CountBuffer profile_count;
  std::size_t grid_cells = 0, bins = 0;    // nz × nx, and bins: the width of a field row

  // Rod snapshots (kRodColumns).
  TimeAxis frame_axis;
  RowDataset frame_id, frame_parent;
  std::array<RowDataset, kRodColumns.size()> frame_columns;
  std::vector<Frame> frames;               // frames[0, frames_used) are buffered; the rest spare
  std::size_t frames_used = 0;

  // Lineage: one row per rod that left.
  RowDataset lineage_id, lineage_parent, lineage_birth, lineage_death, lineage_step, lineage_fate;
  std::vector<std::int64_t> l_id, l_parent, l_step;
  std::vector<double> l_birth, l_death;
  std::vector<std::int8_t> l_fate;

  // The journal of accepted commands, kJournalBytes per row.
  TimeAxis journal_axis;
  RowDataset journal_value;
  std::vector<char> journal_text;
};

}  // namespace rods::recorder_detail
