// A small RAII wrapper around the HDF5 C API (1.10), just what the recorder needs: files in the
// SWMR-ready format, groups, attributes, and datasets that grow along their first dimension
// ("rows": samples, frames, events), optionally also along the second ("width": rods per frame).
//
// Every HDF5 call is checked; a failure throws h5::Error naming the operation, the object and
// the library's innermost reason (HDF5's own error printing is switched off).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rods::h5 {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// An owned hid_t and the function that closes it.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = H5I_INVALID_HID;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  void reset();

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Throws Error("<what>: <HDF5's reason>") when id < 0; returns id.
hid_t check(hid_t id, std::string_view what);
void check_status(herr_t status, std::string_view what);

// Element types, by C++ type.
template <class T> hid_t native_type();
template <> inline hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> inline hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> inline hid_t native_type<std::int8_t>() { return H5T_NATIVE_INT8; }

// A fixed-length, NUL-padded UTF-8 string type of `size` bytes (for rows appended under SWMR;
// attributes and scalar strings are variable-length, which h5py reads as str).
Handle string_type(std::size_t size);
// The enum type h5py reads as numpy bool (FALSE = 0, TRUE = 1 over int8).
Handle bool_type();

class File {
 public:
  // Creates (truncating) `path` with the latest file format, which SWMR needs.
  static File create(const std::string& path);
  // Clears the "open for writing" flags a writer killed in SWMR mode leaves in the superblock
  // (what `h5clear -s` does), so that a plain read-only open works again. Returns false when
  // the file cannot be opened even so (the message in `why`).
  static bool clear_status_flags(const std::string& path, std::string* why = nullptr);
  // True when a plain read-only open of `path` succeeds.
  static bool opens_read_only(const std::string& path);

  hid_t id() const { return file_.get(); }
  const std::string& path() const { return path_; }
  // After the file was renamed (messages name the new path).
  void set_path(std::string path) { path_ = std::move(path); }
  // After this no objects or attributes can be created (HDF5 1.10 SWMR), only rows appended.
  void start_swmr_write();
  // Metadata and raw data to the operating system, in SWMR order.
  void flush();
  // flush() and fsync: the file survives a power loss in the state of this call.
  void sync();
  void close();

 private:
  std::string path_;
  Handle file_;
};

Handle create_group(hid_t loc, const std::string& name);
void hard_link(hid_t target_loc, const std::string& target, hid_t link_loc, const std::string& name);

void set_attribute(hid_t obj, const std::string& name, std::string_view value);
void set_attribute(hid_t obj, const std::string& name, std::int64_t value);
void set_attribute(hid_t obj, const std::string& name, double value);
void set_attribute(hid_t obj, const std::string& name, std::span<const std::int64_t> values);
void set_attribute(hid_t obj, const std::string& name, std::span<const double> values);
void set_attribute(hid_t obj, const std::string& name, const std::vector<std::string>& values);

// A dataset written once: `values` with shape `dims` (empty dims: a scalar).
template <class T>
Handle write_dataset(hid_t loc, const std::string& name, std::span<const T> values,
                     std::vector<hsize_t> dims);
Handle write_string_dataset(hid_t loc, const std::string& name, std::string_view value);
Handle write_bool_dataset(hid_t loc, const std::string& name, bool value);

// A chunked dataset of shape (rows, inner...) that grows by appending rows. With
// `variable_width` the first inner dimension also grows (frames of varying particle number);
// cells never written read as the fill value. `compress`: shuffle + deflate level 1 (the
// padding of snapshots and ids compress well; h5py reads it without plugins).
class RowDataset {
 public:
  RowDataset() = default;
  RowDataset(hid_t loc, const std::string& name, hid_t type, std::vector<hsize_t> inner,
             bool variable_width, hsize_t chunk_rows, const void* fill, bool compress = false);

  hid_t id() const { return dataset_.get(); }
  hsize_t rows() const { return rows_; }
  hsize_t width() const { return inner_.empty() ? 1 : inner_[0]; }

  // Appends `rows` rows from `data` (row-major, rows × width × inner[1..], of the dataset's
  // element type). `width` may exceed the current width only for a variable-width dataset.
  void append(const void* data, hsize_t rows, hsize_t width);
  template <class T>
  void append(std::span<const T> data, hsize_t rows, hsize_t width) {
    append(static_cast<const void*>(data.data()), rows, width);
  }

 private:
  Handle dataset_;
  Handle type_;
  std::vector<hsize_t> inner_;
  bool variable_width_ = false;
  hsize_t rows_ = 0;
  std::string name_;
};

}  // namespace rods::h5
