// The recorder (rods/recorder.hpp): creates the segment's HDF5 file with the layout of
// recorder_layout.hpp, buffers rows in memory (recorder_buffers.hpp) and writes them in blocks. Everything is created before the file switches to SWMR mode (HDF5 1.10
// allows only appending after that); a block writes the values of each family of elements
// first and their shared `step` dataset last, so a reader that trusts the shortest dataset of a
// family never sees a row whose values are missing.
#include "rods/recorder.hpp"
#include "rods/build_id.hpp"

#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <sstream>

#include "h5_file.hpp"
#include "recorder_buffers.hpp"
#include "recorder_layout.hpp"

namespace rods {
namespace {

namespace fs = std::filesystem;
using h5::Handle;
using h5::RowDataset;
using clock_type = std::chrono::steady_clock;

using namespace recorder_detail;  // the layout (recorder_layout.hpp) and buffers (recorder_buffers.hpp)

std::string user_name() {
  if (const char* user = std::getenv("USER"); user != nullptr && user[0] != '\0') return user;
  if (const passwd* pw = ::getpwuid(::getuid()); pw != nullptr) return pw->pw_name;
  return "unknown";
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  ::gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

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

int segment_number(const std::string& name) {
  if (name.size() < 8 || !name.starts_with("run-") || !name.ends_with(".h5")) return -1;
  const std::string digits = name.substr(4, name.size() - 7);
  if (digits.empty() || digits.size() > 9) return -1;
  for (char c : digits) {
    if (c < '0' || c > '9') return -1;
  }
  return std::stoi(digits);
}

std::string segment_name(int k) {
  char text[32];
  std::snprintf(text, sizeof text, "run-%04d.h5", k);
  return text;
}

}  // namespace

std::vector<std::string> recorder_segments(const std::string& dir) {
  std::vector<std::pair<int, std::string>> found;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const int k = segment_number(entry.path().filename().string());
    if (k >= 0 && entry.is_regular_file(ec)) found.emplace_back(k, entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& [k, path] : found) out.push_back(std::move(path));
  return out;
}

struct Recorder::Impl {
  RecorderOptions options;
  int segment = 0;
  h5::File file;
  bool open = false;
  std::vector<std::string> recovered;
  std::vector<SetAside> set_aside;
  Stats stats;

  // Cadences: the next time a snapshot / field is due, and the interval it was planned with.
  double next_snapshot = kInf, snapshot_interval = 0.0;
  double next_field = kInf, field_interval = 0.0;
  clock_type::time_point last_block = clock_type::now();

  TimeAxis sample_axis;
  std::array<CountBuffer, kCounts.size()> counts;
  std::array<SeriesBuffer, kScalars.size()> scalars;

  TimeAxis field_axis;
  std::array<SeriesBuffer, 3> grid;        // xx, zz, xz: rows of nz × nx
  std::array<SeriesBuffer, 2> profile;     // vz, vx: rows of bins
  CountBuffer profile_count;
  std::size_t grid_cells = 0, bins = 0;

  TimeAxis frame_axis;
  RowDataset frame_id, frame_parent;
  std::array<RowDataset, kRodColumns.size()> frame_columns;
  std::vector<Frame> frames;               // frames[0, frames_used) are buffered; the rest spare
  std::size_t frames_used = 0;

  RowDataset lineage_id, lineage_parent, lineage_birth, lineage_death, lineage_step, lineage_fate;
  std::vector<std::int64_t> l_id, l_parent, l_step;
  std::vector<double> l_birth, l_death;
  std::vector<std::int8_t> l_fate;

  TimeAxis journal_axis;
  RowDataset journal_value;
  std::vector<char> journal_text;

  std::string where() const { return "recording to '" + file.path() + "': "; }

  // ---- The segment's file and everything in it, before SWMR -----------------------------------

  // A segment left open by a killed writer is marked closed. One that does not open even then
  // (truncated, overwritten) is moved to DIR/damaged/, where readers do not look: refusing to
  // start would only make systemd restart rodd into the same refusal forever.
  void recover_earlier(const std::vector<std::string>& earlier) {
    for (const std::string& path : earlier) {
      if (h5::File::opens_read_only(path)) continue;
      std::string why;
      if (h5::File::clear_status_flags(path, &why)) {
        recovered.push_back(path);
        continue;
      }
      const fs::path aside = fs::path(options.dir) / "damaged" / fs::path(path).filename();
      std::error_code ec;
      fs::create_directories(aside.parent_path(), ec);
      if (!ec) fs::rename(path, aside, ec);
      if (ec) {
        throw RecorderError("earlier segment '" + path + "' is damaged (" + why + ") and cannot be moved to " +
                            aside.string() + ": " + ec.message());
      }
      set_aside.push_back({path, aside.string(), why});
    }
  }

  // The segment is built under a temporary name and renamed once it is in SWMR mode and
  // flushed: a kill while it is being set up (before SWMR) would leave a file marked open that
  // no reader accepts, so such a file only ever exists as a temporary, removed at the next start.
  void create_file(const World& world) {
    remove_temporaries();
    const std::vector<std::string> earlier = recorder_segments(options.dir);
    segment = earlier.empty() ? 0 : segment_number(fs::path(earlier.back()).filename().string()) + 1;
    recover_earlier(earlier);
    const std::string final_path = options.dir + "/" + segment_name(segment);
    const std::string temporary = options.dir + "/." + segment_name(segment) + ".tmp";
    file = h5::File::create(temporary);
    open = true;
    const hid_t f = file.id();
    const Params& p = world.params();
    const WorldState& s = world.state();

    {
      Handle h5md = h5::create_group(f, "h5md");
      const std::array<std::int64_t, 2> version{1, 1};
      h5::set_attribute(h5md.get(), "version", std::span<const std::int64_t>(version));
      Handle author = h5::create_group(h5md.get(), "author");
      h5::set_attribute(author.get(), "name",
                        std::string_view(options.author.empty() ? user_name() : options.author));
      Handle creator = h5::create_group(h5md.get(), "creator");
      h5::set_attribute(creator.get(), "name", std::string_view("rods"));
      h5::set_attribute(creator.get(), "version", rods::build_id());
    }
    {
      Handle seg = h5::create_group(f, "segment");
      h5::set_attribute(seg.get(), "index", static_cast<std::int64_t>(segment));
      h5::set_attribute(seg.get(), "start_step", s.step);
      h5::set_attribute(seg.get(), "start_time", s.time);
      h5::set_attribute(seg.get(), "started", std::string_view(utc_now()));
      h5::set_attribute(seg.get(), "restart_from", std::string_view(options.restart_from));
      h5::set_attribute(seg.get(), "description", std::string_view(
          "rows of this segment have step > start_step; rows of earlier segments with step > "
          "this start_step are superseded by this one"));
    }
    write_parameters(f, p);
    create_observables(f, p);
    create_particles(f, p);
    create_lineage(f);
    create_journal(f);
    file.start_swmr_write();
    file.flush();
    std::error_code ec;
    fs::rename(temporary, final_path, ec);
    if (ec) throw h5::Error("cannot rename '" + temporary + "' to '" + final_path + "': " + ec.message());
    file.set_path(final_path);
  }

  void remove_temporaries() const {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(options.dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with(".run-") && name.ends_with(".h5.tmp")) fs::remove(entry.path(), ec);
    }
  }

  static void write_parameters(hid_t f, const Params& p) {
    Handle group = h5::create_group(f, "parameters");
    h5::set_attribute(group.get(), "toml", std::string_view(params_to_toml(p)));
    for (const ParamSpec& spec : param_specs()) {
      const std::string name(spec.name);
      const ParamValue value = get_param(p, spec.name);
      Handle ds;
      if (const bool* b = std::get_if<bool>(&value)) ds = h5::write_bool_dataset(group.get(), name, *b);
      else if (const auto* i = std::get_if<std::int64_t>(&value))
        ds = h5::write_dataset<std::int64_t>(group.get(), name, std::span<const std::int64_t>(i, 1), {});
      else if (const double* d = std::get_if<double>(&value))
        ds = h5::write_dataset<double>(group.get(), name, std::span<const double>(d, 1), {});
      else ds = h5::write_string_dataset(group.get(), name, std::get<std::string>(value));
      h5::set_attribute(ds.get(), "unit", std::string_view(spec.unit.empty() ? "1" : spec.unit));
      h5::set_attribute(ds.get(), "description", spec.description);
      h5::set_attribute(ds.get(), "live", static_cast<std::int64_t>(spec.live ? 1 : 0));
    }
  }

  static Handle element_group(hid_t parent, const std::string& name, const char* description) {
    Handle g = h5::create_group(parent, name);
    h5::set_attribute(g.get(), "description", std::string_view(description));
    return g;
  }

  // Snapshots (the variable-width datasets) are compressed: they are most of the file.
  static RowDataset value_dataset(hid_t group, hid_t type, std::vector<hsize_t> inner,
                                  bool variable_width, hsize_t chunk_rows, const void* fill,
                                  const char* unit) {
    RowDataset ds(group, "value", type, std::move(inner), variable_width, chunk_rows, fill,
                  /*compress=*/variable_width);
    h5::set_attribute(ds.id(), "unit", std::string_view(unit));
    return ds;
  }

  void create_observables(hid_t f, const Params& p) {
    Handle obs = h5::create_group(f, "observables");
    for (std::size_t k = 0; k < kCounts.size(); ++k) {
      Handle g = element_group(obs.get(), kCounts[k].name, kCounts[k].description);
      counts[k].dataset = value_dataset(g.get(), H5T_NATIVE_INT64, {}, false, kSampleChunk, &kNoStep, "1");
      if (k == 0) sample_axis.create(f, std::string("/observables/") + kCounts[k].name);
      else sample_axis.link(f, std::string("/observables/") + kCounts[k].name);
    }
    for (std::size_t k = 0; k < kScalars.size(); ++k) {
      Handle g = element_group(obs.get(), kScalars[k].name, kScalars[k].description);
      scalars[k].dataset = value_dataset(g.get(), H5T_NATIVE_DOUBLE, {}, false, kSampleChunk, &kNaN,
                                         kScalars[k].unit);
      sample_axis.link(f, std::string("/observables/") + kScalars[k].name);
    }

    // Fields on their own cadence.
    const auto nx = static_cast<hsize_t>(p.stress_grid_nx);
    const auto nz = static_cast<hsize_t>(p.stress_grid_nz);
    grid_cells = nx * nz;
    bins = static_cast<std::size_t>(p.profile_bins);
    const hsize_t field_chunk = std::max<hsize_t>(1, std::min<hsize_t>(64, 65536 / std::max<hsize_t>(grid_cells, bins)));
    static constexpr std::array<const char*, 3> kGrid = {"stress_grid_xx", "stress_grid_zz", "stress_grid_xz"};
    for (std::size_t k = 0; k < kGrid.size(); ++k) {
      Handle g = element_group(obs.get(), kGrid[k],
                               "local paper stress of rod-rod contacts per cell, rods assigned by "
                               "centre; value[t][iz][ix]; the xz component is (xz + zx)/2; "
                               "Love-Weber is twice it");
      grid[k].dataset = value_dataset(g.get(), H5T_NATIVE_DOUBLE, {nz, nx}, false, field_chunk, &kNaN,
                                      "mass/time^2");
      if (k == 0) field_axis.create(f, std::string("/observables/") + kGrid[k]);
      else field_axis.link(f, std::string("/observables/") + kGrid[k]);
    }
    std::vector<double> cx(nx), cz(nz);
    for (hsize_t i = 0; i < nx; ++i) cx[i] = -0.5 * p.Lx + (static_cast<double>(i) + 0.5) * p.Lx / static_cast<double>(nx);
    for (hsize_t i = 0; i < nz; ++i) cz[i] = -0.5 * p.Lz + (static_cast<double>(i) + 0.5) * p.Lz / static_cast<double>(nz);
    set_unit(h5::write_dataset<double>(obs.get(), "stress_grid_x", cx, {nx}), "d");
    set_unit(h5::write_dataset<double>(obs.get(), "stress_grid_z", cz, {nz}), "d");

    static constexpr std::array<const char*, 2> kProfile = {"velocity_profile_vz", "velocity_profile_vx"};
    for (std::size_t k = 0; k < kProfile.size(); ++k) {
      Handle g = element_group(obs.get(), kProfile[k],
                               "mean velocity component of the rods with centres in each z bin "
                               "(0 where a bin is empty: see velocity_profile_count)");
      profile[k].dataset = value_dataset(g.get(), H5T_NATIVE_DOUBLE, {bins}, false, field_chunk, &kNaN,
                                         "d/time");
      field_axis.link(f, std::string("/observables/") + kProfile[k]);
    }
    {
      Handle g = element_group(obs.get(), "velocity_profile_count", "rods with centres in each z bin");
      profile_count.dataset = value_dataset(g.get(), H5T_NATIVE_INT64, {bins}, false, field_chunk,
                                            &kNoStep, "1");
      field_axis.link(f, "/observables/velocity_profile_count");
    }
    std::vector<double> zb(bins);
    for (std::size_t b = 0; b < bins; ++b) zb[b] = -0.5 * p.Lz + (static_cast<double>(b) + 0.5) * p.Lz / static_cast<double>(bins);
    set_unit(h5::write_dataset<double>(obs.get(), "velocity_profile_z", zb, {bins}), "d");
  }

  static void set_unit(const Handle& ds, const char* unit) {
    h5::set_attribute(ds.get(), "unit", std::string_view(unit));
  }

  void create_particles(hid_t f, const Params& p) {
    Handle particles = h5::create_group(f, "particles");
    Handle rods = h5::create_group(particles.get(), "rods");
    {
      Handle box = h5::create_group(rods.get(), "box");
      h5::set_attribute(box.get(), "dimension", static_cast<std::int64_t>(2));
      h5::set_attribute(box.get(), "boundary", std::vector<std::string>{"none", "none"});
      h5::set_attribute(box.get(), "description", std::string_view(
          "the channel: side walls at x = +-Lx/2, open ends at z = +-Lz/2; coordinates (x, z), "
          "lower corner `offset`"));
      const std::array<double, 2> edges{p.Lx, p.Lz}, offset{-0.5 * p.Lx, -0.5 * p.Lz};
      set_unit(h5::write_dataset<double>(box.get(), "edges", std::span<const double>(edges), {2}), "d");
      set_unit(h5::write_dataset<double>(box.get(), "offset", std::span<const double>(offset), {2}), "d");
    }
    {
      Handle g = element_group(rods.get(), "id", "stable rod id; -1 pads a frame (live rods first, ascending id)");
      frame_id = value_dataset(g.get(), H5T_NATIVE_INT64, {0}, true, 1, &kNoId, "1");
      frame_axis.create(f, "/particles/rods/id");
    }
    {
      Handle g = element_group(rods.get(), "parent_id", "id of the parent rod (-1 for the initial rods and padding)");
      frame_parent = value_dataset(g.get(), H5T_NATIVE_INT64, {0}, true, 1, &kNoId, "1");
      frame_axis.link(f, "/particles/rods/parent_id");
    }
    for (std::size_t k = 0; k < kRodColumns.size(); ++k) {
      const RodColumn& c = kRodColumns[k];
      Handle g = element_group(rods.get(), c.name, c.description);
      std::vector<hsize_t> inner{0};
      inner.insert(inner.end(), c.rest.begin(), c.rest.end());
      frame_columns[k] = value_dataset(g.get(), H5T_NATIVE_DOUBLE, inner, true, 1, &kNaN, c.unit);
      frame_axis.link(f, std::string("/particles/rods/") + c.name);
    }
  }

  void create_lineage(hid_t f) {
    Handle g = h5::create_group(f, "lineage");
    h5::set_attribute(g.get(), "description", std::string_view(
        "one row per rod that left the colony, in the order they left; rods alive at the end of "
        "the record are in the last snapshot"));
    lineage_id = RowDataset(g.get(), "id", H5T_NATIVE_INT64, {}, false, kLineageChunk, &kNoId, true);
    lineage_parent = RowDataset(g.get(), "parent_id", H5T_NATIVE_INT64, {}, false, kLineageChunk, &kNoId, true);
    lineage_birth = RowDataset(g.get(), "birth_time", H5T_NATIVE_DOUBLE, {}, false, kLineageChunk, &kNaN, true);
    lineage_death = RowDataset(g.get(), "death_time", H5T_NATIVE_DOUBLE, {}, false, kLineageChunk, &kNaN, true);
    lineage_step = RowDataset(g.get(), "death_step", H5T_NATIVE_INT64, {}, false, kLineageChunk, &kNoStep, true);
    Handle fate_type(h5::check(H5Tenum_create(H5T_NATIVE_INT8), "H5Tenum_create"), H5Tclose);
    const std::array<std::pair<const char*, std::int8_t>, 4> fates = {{
        {"unknown", 0}, {"divided", RodEvent::kDivided}, {"exited_low", RodEvent::kExitedLow},
        {"exited_high", RodEvent::kExitedHigh}}};
    for (const auto& [name, v] : fates) h5::check_status(H5Tenum_insert(fate_type.get(), name, &v), "H5Tenum_insert");
    const std::int8_t unknown = 0;
    lineage_fate = RowDataset(g.get(), "fate", fate_type.get(), {}, false, kLineageChunk, &unknown, true);
    h5::set_attribute(lineage_birth.id(), "unit", std::string_view("time"));
    h5::set_attribute(lineage_death.id(), "unit", std::string_view("time"));
  }

  void create_journal(hid_t f) {
    Handle g = h5::create_group(f, "journal");
    h5::set_attribute(g.get(), "description", std::string_view(
        "accepted commands that changed the run, one JSON object each, with the step boundary "
        "at which they took effect"));
    journal_axis.create(f, "/journal");
    Handle type = h5::string_type(kJournalBytes);
    const std::vector<char> empty(kJournalBytes, '\0');
    journal_value = RowDataset(g.get(), "value", type.get(), {}, false, 256, empty.data());
  }

  // ---- Rows --------------------------------------------------------------------------------

  void push_sample(const World& world) {
    const WorldState& s = world.state();
    sample_axis.push(s.step, s.time);
    for (std::size_t k = 0; k < kCounts.size(); ++k) counts[k].values.push_back(kCounts[k].get(world));
    for (std::size_t k = 0; k < kScalars.size(); ++k) scalars[k].values.push_back(kScalars[k].get(world));
    stats.samples += 1;
  }

  void push_field(const World& world) {
    const Observables& o = world.observables();
    const WorldState& s = world.state();
    field_axis.push(s.step, s.time);
    const std::array<const std::vector<double>*, 3> g = {&o.field_xx, &o.field_zz, &o.field_xz};
    for (std::size_t k = 0; k < 3; ++k) {
      std::vector<double>& v = grid[k].values;
      if (g[k]->size() == grid_cells) v.insert(v.end(), g[k]->begin(), g[k]->end());
      else v.insert(v.end(), grid_cells, kNaN);
    }
    const std::array<const std::vector<double>*, 2> pr = {&o.profile_vz, &o.profile_vx};
    for (std::size_t k = 0; k < 2; ++k) {
      std::vector<double>& v = profile[k].values;
      if (pr[k]->size() == bins) v.insert(v.end(), pr[k]->begin(), pr[k]->end());
      else v.insert(v.end(), bins, kNaN);
    }
    std::vector<std::int64_t>& c = profile_count.values;
    if (o.profile_count.size() == bins) c.insert(c.end(), o.profile_count.begin(), o.profile_count.end());
    else c.insert(c.end(), bins, 0);
    stats.fields += 1;
  }

  void push_frame(const World& world) {
    if (frames_used == frames.size()) frames.emplace_back();
    Frame& fr = frames[frames_used++];
    const WorldState& s = world.state();
    const RodStore& r = s.rods;
    const std::size_t n = r.size();
    fr.step = s.step;
    fr.time = s.time;
    fr.n = n;
    fr.id.assign(r.id.begin(), r.id.end());
    fr.parent_id.assign(r.parent_id.begin(), r.parent_id.end());
    for (std::size_t k = 0; k < kRodColumns.size(); ++k) fr.columns[k].resize(n * components(kRodColumns[k]));
    const RodVirial w = world.rod_virial();
    const bool have_virial = w.xx.size() == n;
    for (std::size_t i = 0; i < n; ++i) {
      fr.columns[0][2 * i] = r.x[i];
      fr.columns[0][2 * i + 1] = r.z[i];
      fr.columns[1][2 * i] = std::cos(r.theta[i]);
      fr.columns[1][2 * i + 1] = std::sin(r.theta[i]);
      fr.columns[2][2 * i] = r.vx[i];
      fr.columns[2][2 * i + 1] = r.vz[i];
      fr.columns[3][i] = r.length[i];
      fr.columns[4][i] = r.omega[i];
      fr.columns[5][i] = r.growth_rate[i];
      fr.columns[6][i] = r.division_length[i];
      fr.columns[7][i] = r.birth_time[i];
      double* v = &fr.columns[8][4 * i];
      v[0] = have_virial ? w.xx[i] : kNaN;
      v[1] = have_virial ? w.xz[i] : kNaN;
      v[2] = have_virial ? w.zx[i] : kNaN;
      v[3] = have_virial ? w.zz[i] : kNaN;
    }
    frame_axis.push(s.step, s.time);
    stats.snapshots += 1;
  }

  void push_events(const World& world) {
    const WorldState& s = world.state();
    for (const RodEvent& e : world.last_step_events()) {
      l_id.push_back(e.id);
      l_parent.push_back(e.parent_id);
      l_birth.push_back(e.birth_time);
      l_death.push_back(s.time);
      l_step.push_back(s.step);
      l_fate.push_back(static_cast<std::int8_t>(e.fate));
    }
    stats.lineage_rows += static_cast<std::int64_t>(world.last_step_events().size());
  }

  // ---- Blocks -------------------------------------------------------------------------------

  // A block in two phases, each ending in a flush: first every value, then every `step`
  // (and lineage death_step), which readers count rows by. SWMR does not make extents visible
  // in the order they were written, so without the first flush a reader (or a file killed
  // mid-flush) could see a step whose values are not on disk yet.
  void write_values() {
    if (const hsize_t n = sample_axis.buffered(); n > 0) {
      for (CountBuffer& c : counts) {
        c.dataset.append(std::span<const std::int64_t>(c.values), n, 1);
        c.values.clear();
      }
      for (SeriesBuffer& v : scalars) {
        v.dataset.append(std::span<const double>(v.values), n, 1);
        v.values.clear();
      }
    }
    if (const hsize_t n = field_axis.buffered(); n > 0) {
      for (SeriesBuffer& g : grid) {
        g.dataset.append(std::span<const double>(g.values), n, g.dataset.width());
        g.values.clear();
      }
      for (SeriesBuffer& pr : profile) {
        pr.dataset.append(std::span<const double>(pr.values), n, bins);
        pr.values.clear();
      }
      profile_count.dataset.append(std::span<const std::int64_t>(profile_count.values), n, bins);
      profile_count.values.clear();
    }
    write_frame_values();
    if (const hsize_t n = l_id.size(); n > 0) {
      lineage_id.append(std::span<const std::int64_t>(l_id), n, 1);
      lineage_parent.append(std::span<const std::int64_t>(l_parent), n, 1);
      lineage_birth.append(std::span<const double>(l_birth), n, 1);
      lineage_death.append(std::span<const double>(l_death), n, 1);
      lineage_fate.append(std::span<const std::int8_t>(l_fate), n, 1);
      l_id.clear();
      l_parent.clear();
      l_birth.clear();
      l_death.clear();
      l_fate.clear();
    }
    if (const hsize_t n = journal_axis.buffered(); n > 0) {
      journal_value.append(static_cast<const void*>(journal_text.data()), n, 1);
      journal_text.clear();
    }
  }

  void write_steps() {
    for (TimeAxis* axis : {&sample_axis, &field_axis, &frame_axis, &journal_axis}) {
      if (axis->buffered() > 0) axis->write();
    }
    if (const hsize_t n = l_step.size(); n > 0) {
      lineage_step.append(std::span<const std::int64_t>(l_step), n, 1);
      l_step.clear();
    }
  }

  // Frames of a block padded to the widest among them.
  void write_frame_values() {
    if (frames_used == 0) return;
    std::size_t width = 0;
    for (std::size_t f = 0; f < frames_used; ++f) width = std::max(width, frames[f].n);
    const hsize_t rows = frames_used;
    for (std::size_t k = 0; k < kRodColumns.size(); ++k) {
      const std::size_t per = components(kRodColumns[k]);
      std::vector<double> values(rows * width * per, kNaN);
      for (std::size_t f = 0; f < frames_used; ++f) {
        const std::vector<double>& col = frames[f].columns[k];
        std::copy(col.begin(), col.end(), values.begin() + static_cast<std::ptrdiff_t>(f * width * per));
      }
      frame_columns[k].append(std::span<const double>(values), rows, width);
    }
    std::vector<std::int64_t> ints(rows * width);
    for (auto [ds, member] : {std::pair{&frame_parent, &Frame::parent_id}, std::pair{&frame_id, &Frame::id}}) {
      std::fill(ints.begin(), ints.end(), kNoId);
      for (std::size_t f = 0; f < frames_used; ++f) {
        const std::vector<std::int64_t>& col = frames[f].*member;
        std::copy(col.begin(), col.end(), ints.begin() + static_cast<std::ptrdiff_t>(f * width));
      }
      ds->append(std::span<const std::int64_t>(ints), rows, width);
    }
    frames_used = 0;
  }

  bool anything_buffered() const {
    return sample_axis.buffered() > 0 || field_axis.buffered() > 0 || frames_used > 0 ||
           !l_id.empty() || journal_axis.buffered() > 0;
  }

  void write_block(bool durable) {
    if (!open) return;
    if (anything_buffered()) {
      write_values();
      file.flush();
      write_steps();
      stats.blocks += 1;
    }
    if (durable) file.sync();
    else file.flush();
    last_block = clock_type::now();
  }

  bool block_due() const {
    if (sample_axis.buffered() >= options.block_samples || frames_used >= options.block_snapshots ||
        field_axis.buffered() >= options.block_fields || l_id.size() >= 65536) {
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
  if (!fs::is_directory(m.options.dir, ec)) {
    throw RecorderError("recording: data directory '" + m.options.dir + "' does not exist");
  }
  try {
    m.create_file(world);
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
  m.journal_axis.push(step, time);
  const std::size_t at = m.journal_text.size();
  m.journal_text.resize(at + kJournalBytes, '\0');
  std::memcpy(m.journal_text.data() + at, text.data(), std::min(text.size(), kJournalBytes - 1));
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
    m.file.close();
  } catch (const h5::Error& err) {
    m.open = false;
    throw RecorderError(m.where() + err.what());
  }
}

void Recorder::abandon() {
  Impl& m = *impl_;
  m.open = false;  // close() and the destructor leave the file alone from now on
  try {
    m.file.close();  // its datasets close with the Impl; nothing more is written
  } catch (const h5::Error&) {  // the write that failed was reported already
  }
}

std::string Recorder::cursor() const {
  const Impl& m = *impl_;
  return "rods-recorder 1\nsegment " + std::to_string(m.segment) +
         "\nsnapshot_interval " + number(m.snapshot_interval) +
         "\nnext_snapshot_time " + number(m.next_snapshot) +
         "\nfield_interval " + number(m.field_interval) +
         "\nnext_field_time " + number(m.next_field) + "\n";
}

const std::string& Recorder::path() const { return impl_->file.path(); }
int Recorder::segment() const { return impl_->segment; }
const std::vector<std::string>& Recorder::recovered() const { return impl_->recovered; }
const std::vector<Recorder::SetAside>& Recorder::set_aside() const { return impl_->set_aside; }
const Recorder::Stats& Recorder::stats() const { return impl_->stats; }

}  // namespace rods
