// The recorder (rods/recorder.hpp): rows buffered in memory (recorder_buffers.hpp) between
// samples and written in blocks into the segment that recorder_file.cpp created. A block
// writes the values of each family of elements first and their shared `step` dataset last, so
// a reader that trusts the shortest dataset of a family never sees a row whose values are
// missing.
#include "rods/recorder.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "h5_file.hpp"
#include "recorder_buffers.hpp"
#include "recorder_file.hpp"
#include "recorder_layout.hpp"
#include "rod_axis.hpp"
#include "rods/spatial_order.hpp"

namespace rods {
namespace {

using clock_type = std::chrono::steady_clock;

using namespace recorder_detail;  // the layout, the buffers and the segment file

std::string number(double x) {
  char text[40];
  std::snprintf(text, sizeof text, "%.17g", x);
  return text;
}

// The first multiple of `interval` after the step boundary at `time`.
double next_multiple_after(double time, double dt, double interval) {
  if (!(interval > 0)) return kInf;
  return (std::floor((time + 0.5 * dt) / interval) + 1.0) * interval;
}

}  // namespace

struct Recorder::Impl {
  RecorderOptions options;
  SegmentFile segment;      // declared before the buffers: their datasets close before the file
  SegmentBuffers buffers;
  bool open = false;
  Stats stats;

  // Cadences: the next time a snapshot / field is due, and the interval it was planned with.
  double next_snapshot = kInf, snapshot_interval = 0.0;
  double next_field = kInf, field_interval = 0.0;
  clock_type::time_point last_block = clock_type::now();

  std::string where() const { return "recording to '" + segment.file.path() + "': "; }

  // ---- Rows --------------------------------------------------------------------------------

  void push_sample(const World& world) {
    SegmentBuffers& b = buffers;
    const WorldState& s = world.state();
    b.sample_axis.push(s.step, s.time);
    for (std::size_t k = 0; k < kCounts.size(); ++k) b.counts[k].values.push_back(kCounts[k].get(world));
    for (std::size_t k = 0; k < kScalars.size(); ++k) b.scalars[k].values.push_back(kScalars[k].get(world));
    stats.samples += 1;
  }

  void push_field(const World& world) {
    SegmentBuffers& b = buffers;
    const Observables& o = world.observables();
    const WorldState& s = world.state();
    b.field_axis.push(s.step, s.time);
    const std::array<const std::vector<double>*, 3> g = {&o.field_xx, &o.field_zz, &o.field_xz};
    for (std::size_t k = 0; k < 3; ++k) {
      std::vector<double>& v = b.grid[k].values;
      if (g[k]->size() == b.grid_cells) v.insert(v.end(), g[k]->begin(), g[k]->end());
      else v.insert(v.end(), b.grid_cells, kNaN);
    }
    const std::array<const std::vector<double>*, 2> pr = {&o.profile_vz, &o.profile_vx};
    for (std::size_t k = 0; k < 2; ++k) {
      std::vector<double>& v = b.profile[k].values;
      if (pr[k]->size() == b.bins) v.insert(v.end(), pr[k]->begin(), pr[k]->end());
      else v.insert(v.end(), b.bins, kNaN);
    }
    std::vector<std::int64_t>& c = b.profile_count.values;
    if (o.profile_count.size() == b.bins) c.insert(c.end(), o.profile_count.begin(), o.profile_count.end());
    else c.insert(c.end(), b.bins, 0);
    stats.fields += 1;
  }

  void push_frame(const World& world) {
    SegmentBuffers& b = buffers;
    if (b.frames_used == b.frames.size()) b.frames.emplace_back();
    Frame& fr = b.frames[b.frames_used++];
    const WorldState& s = world.state();
    const RodStore& r = s.rods;
    const std::size_t n = r.size();
    fr.step = s.step;
    fr.time = s.time;
    fr.n = n;
    // Rods by ascending id, as the file promises (recorder.hpp), whatever the store's order.
    const std::vector<std::size_t> rows = rows_by_id(r);
    fr.id.resize(n);
    fr.parent_id.resize(n);
    for (std::size_t k = 0; k < kRodColumns.size(); ++k) fr.columns[k].resize(n * components(kRodColumns[k]));
    const RodVirial w = world.rod_virial();
    const bool have_virial = w.xx.size() == n;
    for (std::size_t out = 0; out < n; ++out) {
      const std::size_t i = rows[out];
      fr.id[out] = r.id[i];
      fr.parent_id[out] = r.parent_id[i];
      fr.columns[0][2 * out] = r.x[i];
      fr.columns[0][2 * out + 1] = r.z[i];
      const Vec2 axis = rod_axis(r.theta[i]);  // the axis the engine's contacts used
      fr.columns[1][2 * out] = axis.x;
      fr.columns[1][2 * out + 1] = axis.z;
      fr.columns[2][2 * out] = r.vx[i];
      fr.columns[2][2 * out + 1] = r.vz[i];
      fr.columns[3][out] = r.length[i];
      fr.columns[4][out] = r.omega[i];
      fr.columns[5][out] = r.growth_rate[i];
      fr.columns[6][out] = r.division_length[i];
      fr.columns[7][out] = r.birth_time[i];
      double* v = &fr.columns[8][4 * out];
      v[0] = have_virial ? w.xx[i] : kNaN;
      v[1] = have_virial ? w.xz[i] : kNaN;
      v[2] = have_virial ? w.zx[i] : kNaN;
      v[3] = have_virial ? w.zz[i] : kNaN;
    }
    b.frame_axis.push(s.step, s.time);
    stats.snapshots += 1;
  }

  void push_events(const World& world) {
    SegmentBuffers& b = buffers;
    const WorldState& s = world.state();
    for (const RodEvent& e : world.last_step_events()) {
      b.l_id.push_back(e.id);
      b.l_parent.push_back(e.parent_id);
      b.l_birth.push_back(e.birth_time);
      b.l_death.push_back(s.time);
      b.l_step.push_back(s.step);
      b.l_fate.push_back(static_cast<std::int8_t>(e.fate));
    }
    stats.lineage_rows += static_cast<std::int64_t>(world.last_step_events().size());
  }

  // ---- Blocks -------------------------------------------------------------------------------

  // A block in two phases, each ending in a flush: first every value, then every `step`
  // (and lineage death_step), which readers count rows by. SWMR does not make extents visible
  // in the order they were written, so without the first flush a reader (or a file killed
  // mid-flush) could see a step whose values are not on disk yet.
  void write_values() {
    SegmentBuffers& b = buffers;
    if (const hsize_t n = b.sample_axis.buffered(); n > 0) {
      for (CountBuffer& c : b.counts) {
        c.dataset.append(std::span<const std::int64_t>(c.values), n, 1);
        c.values.clear();
      }
      for (SeriesBuffer& v : b.scalars) {
        v.dataset.append(std::span<const double>(v.values), n, 1);
        v.values.clear();
      }
    }
    if (const hsize_t n = b.field_axis.buffered(); n > 0) {
      for (SeriesBuffer& g : b.grid) {
        g.dataset.append(std::span<const double>(g.values), n, g.dataset.width());
        g.values.clear();
      }
      for (SeriesBuffer& pr : b.profile) {
        pr.dataset.append(std::span<const double>(pr.values), n, b.bins);
        pr.values.clear();
      }
      b.profile_count.dataset.append(std::span<const std::int64_t>(b.profile_count.values), n, b.bins);
      b.profile_count.values.clear();
    }
    write_frame_values();
    if (const hsize_t n = b.l_id.size(); n > 0) {
      b.lineage_id.append(std::span<const std::int64_t>(b.l_id), n, 1);
      b.lineage_parent.append(std::span<const std::int64_t>(b.l_parent), n, 1);
      b.lineage_birth.append(std::span<const double>(b.l_birth), n, 1);
      b.lineage_death.append(std::span<const double>(b.l_death), n, 1);
      b.lineage_fate.append(std::span<const std::int8_t>(b.l_fate), n, 1);
      b.l_id.clear();
      b.l_parent.clear();
      b.l_birth.clear();
      b.l_death.clear();
      b.l_fate.clear();
    }
    if (const hsize_t n = b.journal_axis.buffered(); n > 0) {
      b.journal_value.append(static_cast<const void*>(b.journal_text.data()), n, 1);
      b.journal_text.clear();
    }
  }

  void write_steps() {
    SegmentBuffers& b = buffers;
    for (TimeAxis* axis : {&b.sample_axis, &b.field_axis, &b.frame_axis, &b.journal_axis}) {
      if (axis->buffered() > 0) axis->write();
    }
    if (const hsize_t n = b.l_step.size(); n > 0) {
      b.lineage_step.append(std::span<const std::int64_t>(b.l_step), n, 1);
      b.l_step.clear();
    }
  }

  // Frames of a block padded to the widest among them.
  void write_frame_values() {
    SegmentBuffers& b = buffers;
    if (b.frames_used == 0) return;
    std::size_t width = 0;
    for (std::size_t f = 0; f < b.frames_used; ++f) width = std::max(width, b.frames[f].n);
    const hsize_t rows = b.frames_used;
    for (std::size_t k = 0; k < kRodColumns.size(); ++k) {
      const std::size_t per = components(kRodColumns[k]);
      std::vector<double> values(rows * width * per, kNaN);
      for (std::size_t f = 0; f < b.frames_used; ++f) {
        const std::vector<double>& col = b.frames[f].columns[k];
        std::copy(col.begin(), col.end(), values.begin() + static_cast<std::ptrdiff_t>(f * width * per));
      }
      b.frame_columns[k].append(std::span<const double>(values), rows, width);
    }
    std::vector<std::int64_t> ints(rows * width);
    for (auto [ds, member] : {std::pair{&b.frame_parent, &Frame::parent_id}, std::pair{&b.frame_id, &Frame::id}}) {
      std::fill(ints.begin(), ints.end(), kNoId);
      for (std::size_t f = 0; f < b.frames_used; ++f) {
        const std::vector<std::int64_t>& col = b.frames[f].*member;
        std::copy(col.begin(), col.end(), ints.begin() + static_cast<std::ptrdiff_t>(f * width));
      }
      ds->append(std::span<const std::int64_t>(ints), rows, width);
    }
    b.frames_used = 0;
  }

  bool anything_buffered() const {
    const SegmentBuffers& b = buffers;
    return b.sample_axis.buffered() > 0 || b.field_axis.buffered() > 0 || b.frames_used > 0 ||
           !b.l_id.empty() || b.journal_axis.buffered() > 0;
  }

  void write_block(bool durable) {
    if (!open) return;
    if (anything_buffered()) {
      write_values();
      segment.file.flush();
      write_steps();
      stats.blocks += 1;
    }
    if (durable) segment.file.sync();
    else segment.file.flush();
    last_block = clock_type::now();
  }

  bool block_due() const {
    const SegmentBuffers& b = buffers;
    if (b.sample_axis.buffered() >= options.block_samples || b.frames_used >= options.block_snapshots ||
        b.field_axis.buffered() >= options.block_fields || b.l_id.size() >= 65536) {
      return true;
    }
    return std::chrono::duration<double>(clock_type::now() - last_block).count() >= options.flush_every_s;
  }

  // Cadence of snapshots and fields: due at a sample at or after the planned time; a live
  // change of the interval plans anew from now.
  static bool due(double& next, double& planned_interval, double interval, double time, double dt) {
    if (interval != planned_interval) {
      planned_interval = interval;
      next = next_multiple_after(time - dt, dt, interval);  // a multiple reached now is due now
    }
    if (!(interval > 0) || time + 0.5 * dt < next) return false;
    next = next_multiple_after(time, dt, interval);
    return true;
  }

  void parse_cursor(std::string_view text, const Params& p, double time) {
    snapshot_interval = p.snapshot_interval;
    field_interval = p.field_interval;
    next_snapshot = next_multiple_after(time, p.dt, snapshot_interval);
    next_field = next_multiple_after(time, p.dt, field_interval);
    if (text.empty()) return;
    std::istringstream in{std::string(text)};
    std::string magic, key;
    int version = 0;
    in >> magic >> version;
    if (magic != "rods-recorder" || version != 1) {
      throw RecorderError("the checkpoint's recorder cursor is not one this build reads ('" +
                          std::string(text.substr(0, 40)) + "')");
    }
    double saved_snapshot_interval = kNaN, saved_field_interval = kNaN;
    double saved_next_snapshot = kNaN, saved_next_field = kNaN;
    std::string value;
    while (in >> key >> value) {
      const double x = std::strtod(value.c_str(), nullptr);
      if (key == "snapshot_interval") saved_snapshot_interval = x;
      else if (key == "next_snapshot_time") saved_next_snapshot = x;
      else if (key == "field_interval") saved_field_interval = x;
      else if (key == "next_field_time") saved_next_field = x;
    }
    // The plan survives only if the checkpoint ran with the interval in force now.
    if (saved_snapshot_interval == snapshot_interval && !std::isnan(saved_next_snapshot)) next_snapshot = saved_next_snapshot;
    if (saved_field_interval == field_interval && !std::isnan(saved_next_field)) next_field = saved_next_field;
  }
};

Recorder::Recorder(RecorderOptions options, const World& world, std::string_view cursor)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  m.parse_cursor(cursor, world.params(), world.state().time);
  std::error_code ec;
  if (!std::filesystem::is_directory(m.options.dir, ec)) {
    throw RecorderError("recording: data directory '" + m.options.dir + "' does not exist");
  }
  try {
    create_segment(m.options, world, m.segment, m.buffers);
    m.open = true;
  } catch (const h5::Error& err) {
    throw RecorderError("recording in '" + m.options.dir + "': " + err.what());
  }
}

Recorder::~Recorder() {
  try {
    close();
  } catch (...) {  // close() reports; a destructor must not throw
  }
}

void Recorder::after_step(const World& world) {
  Impl& m = *impl_;
  const bool sampled = world.sampled_last_step();
  if (!sampled && world.last_step_events().empty()) return;
  if (!m.open) throw RecorderError("recording: the recorder is closed");
  const auto t0 = clock_type::now();
  try {
    m.push_events(world);
    if (sampled) {
      const Params& p = world.params();
      const double t = world.state().time;
      m.push_sample(world);
      if (Impl::due(m.next_field, m.field_interval, p.field_interval, t, p.dt)) m.push_field(world);
      if (Impl::due(m.next_snapshot, m.snapshot_interval, p.snapshot_interval, t, p.dt)) m.push_frame(world);
      if (m.block_due()) m.write_block(false);
    }
  } catch (const h5::Error& err) {
    throw RecorderError(m.where() + err.what());
  }
  m.stats.seconds += std::chrono::duration<double>(clock_type::now() - t0).count();
}

void Recorder::record_command(std::int64_t step, double time, std::string_view text) {
  Impl& m = *impl_;
  SegmentBuffers& b = m.buffers;
  b.journal_axis.push(step, time);
  const std::size_t at = b.journal_text.size();
  b.journal_text.resize(at + kJournalBytes, '\0');
  std::memcpy(b.journal_text.data() + at, text.data(), std::min(text.size(), kJournalBytes - 1));
  m.stats.commands += 1;
}

void Recorder::flush(bool durable) {
  Impl& m = *impl_;
  const auto t0 = clock_type::now();
  try {
    m.write_block(durable);
  } catch (const h5::Error& err) {
    throw RecorderError(m.where() + err.what());
  }
  m.stats.seconds += std::chrono::duration<double>(clock_type::now() - t0).count();
}

void Recorder::close() {
  Impl& m = *impl_;
  if (!m.open) return;
  try {
    m.write_block(true);
    m.open = false;
    m.segment.file.close();
  } catch (const h5::Error& err) {
    m.open = false;
    throw RecorderError(m.where() + err.what());
  }
}

void Recorder::abandon() {
  Impl& m = *impl_;
  m.open = false;  // close() and the destructor leave the file alone from now on
  try {
    m.segment.file.close();  // its datasets close with the Impl; nothing more is written
  } catch (const h5::Error&) {  // the write that failed was reported already
  }
}

std::string Recorder::cursor() const {
  const Impl& m = *impl_;
  return "rods-recorder 1\nsegment " + std::to_string(m.segment.index) +
         "\nsnapshot_interval " + number(m.snapshot_interval) +
         "\nnext_snapshot_time " + number(m.next_snapshot) +
         "\nfield_interval " + number(m.field_interval) +
         "\nnext_field_time " + number(m.next_field) + "\n";
}

const std::string& Recorder::path() const { return impl_->segment.file.path(); }
int Recorder::segment() const { return impl_->segment.index; }
const std::vector<std::string>& Recorder::recovered() const { return impl_->segment.recovered; }
const std::vector<Recorder::SetAside>& Recorder::set_aside() const { return impl_->segment.set_aside; }
const Recorder::Stats& Recorder::stats() const { return impl_->stats; }

}  // namespace rods
