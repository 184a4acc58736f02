#include "h5_file.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>

namespace rods::h5 {
namespace {

// HDF5 prints its error stack to stderr by default; we turn that into exception messages.
void quiet_library() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

herr_t collect(unsigned /*n*/, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::vector<std::string>*>(data);
  if (err->desc != nullptr && err->desc[0] != '\0') out->emplace_back(err->desc);
  return 0;
}

// "outermost reason (innermost reason)" from the current error stack, which is then cleared.
std::string library_reason() {
  std::vector<std::string> descs;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, collect, &descs);
  H5Eclear2(H5E_DEFAULT);
  if (descs.empty()) return "unknown HDF5 error";
  if (descs.size() == 1 || descs.front() == descs.back()) return descs.front();
  return descs.front() + " (" + descs.back() + ")";
}

Handle owned(hid_t id, Handle::Closer close, std::string_view what) {
  return Handle(check(id, what), close);
}

Handle scalar_space() { return owned(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate"); }

Handle simple_space(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return scalar_space();
  return owned(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
               "H5Screate_simple");
}

void write_attribute(hid_t obj, const std::string& name, hid_t type, const Handle& space,
                     const void* data) {
  if (H5Aexists(obj, name.c_str()) > 0) check_status(H5Adelete(obj, name.c_str()), "H5Adelete " + name);
  Handle attr = owned(H5Acreate2(obj, name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose, "create attribute '" + name + "'");
  check_status(H5Awrite(attr.get(), type, data), "write attribute '" + name + "'");
}

}  // namespace

void Handle::reset() {
  if (id_ >= 0 && close_ != nullptr) close_(id_);
  id_ = H5I_INVALID_HID;
}

hid_t check(hid_t id, std::string_view what) {
  if (id < 0) throw Error(std::string(what) + ": " + library_reason());
  return id;
}

void check_status(herr_t status, std::string_view what) {
  if (status < 0) throw Error(std::string(what) + ": " + library_reason());
}

Handle string_type(std::size_t size) {
  Handle type = owned(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check_status(H5Tset_size(type.get(), std::max<std::size_t>(size, 1)), "H5Tset_size");
  check_status(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "H5Tset_strpad");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return type;
}

// Variable-length UTF-8: h5py reads it as str (fixed-length strings come back as bytes).
Handle vlen_string_type() {
  Handle type = owned(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check_status(H5Tset_size(type.get(), H5T_VARIABLE), "H5Tset_size");
  check_status(H5Tset_cset(type.get(), H5T_CSET_UTF8), "H5Tset_cset");
  return type;
}

Handle bool_type() {
  Handle type = owned(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose, "H5Tenum_create");
  const std::int8_t f = 0, t = 1;
  check_status(H5Tenum_insert(type.get(), "FALSE", &f), "H5Tenum_insert");
  check_status(H5Tenum_insert(type.get(), "TRUE", &t), "H5Tenum_insert");
  return type;
}

// ---- File ---------------------------------------------------------------------------------------

File File::create(const std::string& path) {
  quiet_library();
  File f;
  f.path_ = path;
  Handle fapl = owned(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "H5Pcreate");
  check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_LATEST, H5F_LIBVER_LATEST),
               "H5Pset_libver_bounds");
  f.file_ = owned(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose,
                  "cannot create HDF5 file '" + path + "'");
  return f;
}

bool File::clear_status_flags(const std::string& path, std::string* why) {
  quiet_library();
  try {
    Handle fapl = owned(H5Pcreate(H5P_FILE_ACCESS), H5Pclose, "H5Pcreate");
    // A private property of HDF5 1.10 (the one h5clear sets): open even though the superblock
    // says a writer has the file, and clear that mark.
    hbool_t clear = 1;
    check_status(H5Pset(fapl.get(), "clear_status_flags", &clear), "set clear_status_flags");
    Handle file = owned(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.get()), H5Fclose,
                        "cannot open '" + path + "'");
    file.reset();
    return true;
  } catch (const Error& err) {
    if (why != nullptr) *why = err.what();
    return false;
  }
}

bool File::opens_read_only(const std::string& path) {
  quiet_library();
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  H5Fclose(id);
  return true;
}

void File::start_swmr_write() {
  check_status(H5Fstart_swmr_write(file_.get()), "H5Fstart_swmr_write '" + path_ + "'");
}

void File::flush() {
  check_status(H5Fflush(file_.get(), H5F_SCOPE_GLOBAL), "H5Fflush '" + path_ + "'");
}

void File::sync() {
  flush();
  void* handle = nullptr;
  check_status(H5Fget_vfd_handle(file_.get(), H5P_DEFAULT, &handle), "H5Fget_vfd_handle");
  // The default (sec2) driver's handle is a pointer to its file descriptor.
  const int fd = *static_cast<int*>(handle);
  if (::fsync(fd) != 0) throw Error("fsync '" + path_ + "': " + std::strerror(errno));
}

void File::close() {
  if (!file_) return;
  const hid_t id = file_.get();
  const herr_t status = H5Fclose(id);
  file_ = Handle();  // closed (or beyond repair) either way
  check_status(status, "H5Fclose '" + path_ + "'");
}

// ---- Groups, links, attributes -------------------------------------------------------------

Handle create_group(hid_t loc, const std::string& name) {
  return owned(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
               "create group '" + name + "'");
}

void hard_link(hid_t target_loc, const std::string& target, hid_t link_loc, const std::string& name) {
  check_status(H5Lcreate_hard(target_loc, target.c_str(), link_loc, name.c_str(), H5P_DEFAULT,
                              H5P_DEFAULT),
               "link '" + name + "' -> '" + target + "'");
}

void set_attribute(hid_t obj, const std::string& name, std::string_view value) {
  Handle type = vlen_string_type();
  const std::string text(value);
  const char* data = text.c_str();
  write_attribute(obj, name, type.get(), scalar_space(), &data);
}

void set_attribute(hid_t obj, const std::string& name, std::int64_t value) {
  write_attribute(obj, name, H5T_NATIVE_INT64, scalar_space(), &value);
}

void set_attribute(hid_t obj, const std::string& name, double value) {
  write_attribute(obj, name, H5T_NATIVE_DOUBLE, scalar_space(), &value);
}

void set_attribute(hid_t obj, const std::string& name, std::span<const std::int64_t> values) {
  write_attribute(obj, name, H5T_NATIVE_INT64, simple_space({values.size()}), values.data());
}

void set_attribute(hid_t obj, const std::string& name, std::span<const double> values) {
  write_attribute(obj, name, H5T_NATIVE_DOUBLE, simple_space({values.size()}), values.data());
}

void set_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values) {
  Handle type = vlen_string_type();
  std::vector<const char*> data;
  for (const std::string& v : values) data.push_back(v.c_str());
  write_attribute(obj, name, type.get(), simple_space({values.size()}), data.data());
}

// ---- Datasets --------------------------------------------------------------------------------

template <class T>
Handle write_dataset(hid_t loc, const std::string& name, std::span<const T> values,
                     std::vector<hsize_t> dims) {
  Handle space = simple_space(dims);
  Handle ds = owned(H5Dcreate2(loc, name.c_str(), native_type<T>(), space.get(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT),
                    H5Dclose, "create dataset '" + name + "'");
  check_status(H5Dwrite(ds.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()),
               "write dataset '" + name + "'");
  return ds;
}
template Handle write_dataset<double>(hid_t, const std::string&, std::span<const double>,
                                      std::vector<hsize_t>);
template Handle write_dataset<std::int64_t>(hid_t, const std::string&,
                                            std::span<const std::int64_t>, std::vector<hsize_t>);

Handle write_string_dataset(hid_t loc, const std::string& name, std::string_view value) {
  Handle type = vlen_string_type();
  Handle space = scalar_space();
  Handle ds = owned(H5Dcreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT),
                    H5Dclose, "create dataset '" + name + "'");
  const std::string text(value);
  const char* data = text.c_str();
  check_status(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &data),
               "write dataset '" + name + "'");
  return ds;
}

Handle write_bool_dataset(hid_t loc, const std::string& name, bool value) {
  Handle type = bool_type();
  Handle space = scalar_space();
  Handle ds = owned(H5Dcreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                               H5P_DEFAULT, H5P_DEFAULT),
                    H5Dclose, "create dataset '" + name + "'");
  const std::int8_t v = value ? 1 : 0;
  check_status(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &v),
               "write dataset '" + name + "'");
  return ds;
}

RowDataset::RowDataset(hid_t loc, const std::string& name, hid_t type, std::vector<hsize_t> inner,
                       bool variable_width, hsize_t chunk_rows, const void* fill, bool compress)
    : inner_(std::move(inner)), variable_width_(variable_width), name_(name) {
  // Variable width starts at 0 columns; the chunk spans up to kChunkWidth rods of a frame.
  constexpr hsize_t kChunkWidth = 1024;
  if (variable_width_ && inner_.empty()) throw Error("dataset '" + name + "': variable width needs a width dimension");
  std::vector<hsize_t> dims{0}, max_dims{H5S_UNLIMITED}, chunk{std::max<hsize_t>(chunk_rows, 1)};
  for (std::size_t k = 0; k < inner_.size(); ++k) {
    const bool grows = variable_width_ && k == 0;
    if (grows) inner_[k] = 0;
    dims.push_back(inner_[k]);
    max_dims.push_back(grows ? H5S_UNLIMITED : inner_[k]);
    chunk.push_back(grows ? kChunkWidth : std::max<hsize_t>(inner_[k], 1));
  }
  Handle space = owned(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), max_dims.data()),
                       H5Sclose, "H5Screate_simple");
  Handle dcpl = owned(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "H5Pcreate");
  check_status(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
               "H5Pset_chunk " + name);
  if (fill != nullptr) check_status(H5Pset_fill_value(dcpl.get(), type, fill), "H5Pset_fill_value " + name);
  if (compress && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    check_status(H5Pset_shuffle(dcpl.get()), "H5Pset_shuffle " + name);
    check_status(H5Pset_deflate(dcpl.get(), 1), "H5Pset_deflate " + name);
  }
  type_ = owned(H5Tcopy(type), H5Tclose, "H5Tcopy");
  dataset_ = owned(H5Dcreate2(loc, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(),
                              H5P_DEFAULT),
                   H5Dclose, "create dataset '" + name + "'");
}

void RowDataset::append(const void* data, hsize_t rows, hsize_t width) {
  if (rows == 0) return;
  if (!inner_.empty() && !variable_width_ && width != inner_[0]) {
    throw Error("dataset '" + name_ + "': rows of width " + std::to_string(width) +
                " do not fit its width " + std::to_string(inner_[0]));
  }
  if (variable_width_ && width > inner_[0]) inner_[0] = width;
  std::vector<hsize_t> dims{rows_ + rows};
  dims.insert(dims.end(), inner_.begin(), inner_.end());
  check_status(H5Dset_extent(dataset_.get(), dims.data()), "extend dataset '" + name_ + "'");
  Handle file_space = owned(H5Dget_space(dataset_.get()), H5Sclose, "H5Dget_space");
  std::vector<hsize_t> offset(dims.size(), 0), count{rows};
  offset[0] = rows_;
  count.insert(count.end(), inner_.begin(), inner_.end());
  if (!inner_.empty()) count[1] = width;
  if (width > 0 || inner_.empty()) {
    check_status(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, offset.data(), nullptr,
                                     count.data(), nullptr),
                 "select rows of '" + name_ + "'");
    Handle mem_space = owned(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                             H5Sclose, "H5Screate_simple");
    check_status(H5Dwrite(dataset_.get(), type_.get(), mem_space.get(), file_space.get(),
                          H5P_DEFAULT, data),
                 "write rows of '" + name_ + "'");
  }
  rows_ += rows;
}

}  // namespace rods::h5
