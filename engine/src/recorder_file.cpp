// The recorder's segment file (recorder_file.hpp): the segments of a data directory, their
// recovery, and a new segment's groups, attributes and datasets, all created before the file
// switches to SWMR mode (HDF5 1.10 allows only appending after that).
#include "recorder_file.hpp"

#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <span>
#include <string_view>
#include <utility>

#include "recorder_layout.hpp"
#include "rods/build_id.hpp"
#include "rods/params.hpp"

namespace rods {
namespace recorder_detail {
namespace {

namespace fs = std::filesystem;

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

std::string segment_name(int k) {
  char text[32];
  std::snprintf(text, sizeof text, "run-%04d.h5", k);
  return text;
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

void remove_temporaries(const std::string& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(".run-") && name.ends_with(".h5.tmp")) fs::remove(entry.path(), ec);
  }
}

// A segment left open by a killed writer is marked closed. One that does not open even then
// (truncated, overwritten) is moved to DIR/damaged/, where readers do not look: refusing to
// start would only make systemd restart rodd into the same refusal forever.
void recover_earlier(const std::vector<std::string>& earlier, const std::string& dir, SegmentFile& segment) {
  for (const std::string& path : earlier) {
    if (h5::File::opens_read_only(path)) continue;
    std::string why;
    if (h5::File::clear_status_flags(path, &why)) {
      segment.recovered.push_back(path);
      continue;
    }
    const fs::path aside = fs::path(dir) / "damaged" / fs::path(path).filename();
    std::error_code ec;
    fs::create_directories(aside.parent_path(), ec);
    if (!ec) fs::rename(path, aside, ec);
    if (ec) {
      throw RecorderError("earlier segment '" + path + "' is damaged (" + why + ") and cannot be moved to " +
                          aside.string() + ": " + ec.message());
    }
    segment.set_aside.push_back({path, aside.string(), why});
  }
}

void write_parameters(hid_t f, const Params& p) {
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

void set_unit(const Handle& ds, const char* unit) {
  h5::set_attribute(ds.get(), "unit", std::string_view(unit));
}

Handle element_group(hid_t parent, const std::string& name, const char* description) {
  Handle g = h5::create_group(parent, name);
  h5::set_attribute(g.get(), "description", std::string_view(description));
  return g;
}

// Snapshots (the variable-width datasets) are compressed: they are most of the file.
RowDataset value_dataset(hid_t group, hid_t type, std::vector<hsize_t> inner,
                         bool variable_width, hsize_t chunk_rows, const void* fill, const char* unit) {
  RowDataset ds(group, "value", type, std::move(inner), variable_width, chunk_rows, fill,
                /*compress=*/variable_width);
  h5::set_attribute(ds.id(), "unit", std::string_view(unit));
  return ds;
}

void create_observables(hid_t f, const Params& p, SegmentBuffers& buffers) {
  Handle obs = h5::create_group(f, "observables");
  for (std::size_t k = 0; k < kCounts.size(); ++k) {
    Handle g = element_group(obs.get(), kCounts[k].name, kCounts[k].description);
    buffers.counts[k].dataset = value_dataset(g.get(), H5T_NATIVE_INT64, {}, false, kSampleChunk, &kNoStep, "1");
    if (k == 0) buffers.sample_axis.create(f, std::string("/observables/") + kCounts[k].name);
    else buffers.sample_axis.link(f, std::string("/observables/") + kCounts[k].name);
  }
  for (std::size_t k = 0; k < kScalars.size(); ++k) {
    Handle g = element_group(obs.get(), kScalars[k].name, kScalars[k].description);
    buffers.scalars[k].dataset = value_dataset(g.get(), H5T_NATIVE_DOUBLE, {}, false, kSampleChunk, &kNaN,
                                       kScalars[k].unit);
    buffers.sample_axis.link(f, std::string("/observables/") + kScalars[k].name);
  }

  // Fields on their own cadence.
  const auto nx = static_cast<hsize_t>(p.stress_grid_nx);
  const auto nz = static_cast<hsize_t>(p.stress_grid_nz);
  const std::size_t grid_cells = nx * nz;
  const std::size_t bins = static_cast<std::size_t>(p.profile_bins);
  buffers.grid_cells = grid_cells;
  buffers.bins = bins;
  const hsize_t field_chunk = std::max<hsize_t>(1, std::min<hsize_t>(64, 65536 / std::max<hsize_t>(grid_cells, bins)));
  static constexpr std::array<const char*, 3> kGrid = {"stress_grid_xx", "stress_grid_zz", "stress_grid_xz"};
  for (std::size_t k = 0; k < kGrid.size(); ++k) {
    Handle g = element_group(obs.get(), kGrid[k],
                             "local paper stress of rod-rod contacts per cell, rods assigned by "
                             "centre; value[t][iz][ix]; the xz component is (xz + zx)/2; "
                             "Love-Weber is twice it");
    buffers.grid[k].dataset = value_dataset(g.get(), H5T_NATIVE_DOUBLE, {nz, nx}, false, field_chunk, &kNaN,
                                    "mass/time^2");
    if (k == 0) buffers.field_axis.create(f, std::string("/observables/") + kGrid[k]);
    else buffers.field_axis.link(f, std::string("/observables/") + kGrid[k]);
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
    buffers.profile[k].dataset = value_dataset(g.get(), H5T_NATIVE_DOUBLE, {bins}, false, field_chunk, &kNaN,
                                       "d/time");
    buffers.field_axis.link(f, std::string("/observables/") + kProfile[k]);
  }
  {
    Handle g = element_group(obs.get(), "velocity_profile_count", "rods with centres in each z bin");
    buffers.profile_count.dataset = value_dataset(g.get(), H5T_NATIVE_INT64, {bins}, false, field_chunk,
                                          &kNoStep, "1");
    buffers.field_axis.link(f, "/observables/velocity_profile_count");
  }
  std::vector<double> zb(bins);
  for (std::size_t b = 0; b < bins; ++b) zb[b] = -0.5 * p.Lz + (static_cast<double>(b) + 0.5) * p.Lz / static_cast<double>(bins);
  set_unit(h5::write_dataset<double>(obs.get(), "velocity_profile_z", zb, {bins}), "d");
}

void create_particles(hid_t f, const Params& p, SegmentBuffers& buffers) {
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
    buffers.frame_id = value_dataset(g.get(), H5T_NATIVE_INT64, {0}, true, 1, &kNoId, "1");
    buffers.frame_axis.create(f, "/particles/rods/id");
  }
  {
    Handle g = element_group(rods.get(), "parent_id", "id of the parent rod (-1 for the initial rods and padding)");
    buffers.frame_parent = value_dataset(g.get(), H5T_NATIVE_INT64, {0}, true, 1, &kNoId, "1");
    buffers.frame_axis.link(f, "/particles/rods/parent_id");
  }
  for (std::size_t k = 0; k < kRodColumns.size(); ++k) {
    const RodColumn& c = kRodColumns[k];
    Handle g = element_group(rods.get(), c.name, c.description);
    std::vector<hsize_t> inner{0};
    inner.insert(inner.end(), c.rest.begin(), c.rest.end());
    buffers.frame_columns[k] = value_dataset(g.get(), H5T_NATIVE_DOUBLE, inner, true, 1, &kNaN, c.unit);
    buffers.frame_axis.link(f, std::string("/particles/rods/") + c.name);
  }
}

void create_lineage(hid_t f, SegmentBuffers& buffers) {
  Handle g = h5::create_group(f, "lineage");
  h5::set_attribute(g.get(), "description", std::string_view(
      "one row per rod that left the colony, in the order they left; rods alive at the end of "
      "the record are in the last snapshot"));
  buffers.lineage_id = RowDataset(g.get(), "id", H5T_NATIVE_INT64, {}, false, kLineageChunk, &kNoId, true);
  buffers.lineage_parent = RowDataset(g.get(), "parent_id", H5T_NATIVE_INT64, {}, false, kLineageChunk, &kNoId, true);
  buffers.lineage_birth = RowDataset(g.get(), "birth_time", H5T_NATIVE_DOUBLE, {}, false, kLineageChunk, &kNaN, true);
  buffers.lineage_death = RowDataset(g.get(), "death_time", H5T_NATIVE_DOUBLE, {}, false, kLineageChunk, &kNaN, true);
  buffers.lineage_step = RowDataset(g.get(), "death_step", H5T_NATIVE_INT64, {}, false, kLineageChunk, &kNoStep, true);
  Handle fate_type(h5::check(H5Tenum_create(H5T_NATIVE_INT8), "H5Tenum_create"), H5Tclose);
  const std::array<std::pair<const char*, std::int8_t>, 4> fates = {{
      {"unknown", 0}, {"divided", RodEvent::kDivided}, {"exited_low", RodEvent::kExitedLow},
      {"exited_high", RodEvent::kExitedHigh}}};
  for (const auto& [name, v] : fates) h5::check_status(H5Tenum_insert(fate_type.get(), name, &v), "H5Tenum_insert");
  const std::int8_t unknown = 0;
  buffers.lineage_fate = RowDataset(g.get(), "fate", fate_type.get(), {}, false, kLineageChunk, &unknown, true);
  h5::set_attribute(buffers.lineage_birth.id(), "unit", std::string_view("time"));
  h5::set_attribute(buffers.lineage_death.id(), "unit", std::string_view("time"));
}

void create_journal(hid_t f, SegmentBuffers& buffers) {
  Handle g = h5::create_group(f, "journal");
  h5::set_attribute(g.get(), "description", std::string_view(
      "accepted commands that changed the run, one JSON object each, with the step boundary "
      "at which they took effect"));
  buffers.journal_axis.create(f, "/journal");
  Handle type = h5::string_type(kJournalBytes);
  const std::vector<char> empty(kJournalBytes, '\0');
  buffers.journal_value = RowDataset(g.get(), "value", type.get(), {}, false, 256, empty.data());
}

}  // namespace

// The segment is built under a temporary name and renamed once it is in SWMR mode and
// flushed: a kill while it is being set up (before SWMR) would leave a file marked open that
// no reader accepts, so such a file only ever exists as a temporary, removed at the next start.
void create_segment(const RecorderOptions& options, const World& world, SegmentFile& segment,
                    SegmentBuffers& buffers) {
  remove_temporaries(options.dir);
  const std::vector<std::string> earlier = recorder_segments(options.dir);
  segment.index = earlier.empty() ? 0 : segment_number(fs::path(earlier.back()).filename().string()) + 1;
  recover_earlier(earlier, options.dir, segment);
  const std::string final_path = options.dir + "/" + segment_name(segment.index);
  const std::string temporary = options.dir + "/." + segment_name(segment.index) + ".tmp";
  segment.file = h5::File::create(temporary);
  const hid_t f = segment.file.id();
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
    h5::set_attribute(seg.get(), "index", static_cast<std::int64_t>(segment.index));
    h5::set_attribute(seg.get(), "start_step", s.step);
    h5::set_attribute(seg.get(), "start_time", s.time);
    h5::set_attribute(seg.get(), "started", std::string_view(utc_now()));
    h5::set_attribute(seg.get(), "restart_from", std::string_view(options.restart_from));
    h5::set_attribute(seg.get(), "description", std::string_view(
        "rows of this segment have step > start_step; rows of earlier segments with step > "
        "this start_step are superseded by this one"));
  }
  write_parameters(f, p);
  create_observables(f, p, buffers);
  create_particles(f, p, buffers);
  create_lineage(f, buffers);
  create_journal(f, buffers);
  segment.file.start_swmr_write();
  segment.file.flush();
  std::error_code ec;
  fs::rename(temporary, final_path, ec);
  if (ec) throw h5::Error("cannot rename '" + temporary + "' to '" + final_path + "': " + ec.message());
  segment.file.set_path(final_path);
}


}  // namespace recorder_detail

std::vector<std::string> recorder_segments(const std::string& dir) {
  std::vector<std::pair<int, std::string>> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const int k = recorder_detail::segment_number(entry.path().filename().string());
    if (k >= 0 && entry.is_regular_file(ec)) found.emplace_back(k, entry.path().string());
  }
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& [k, path] : found) out.push_back(std::move(path));
  return out;
}

}  // namespace rods
