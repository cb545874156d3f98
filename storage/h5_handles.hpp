// HDF5 handles and error stack for storage's HDF5 files (internal to storage/).
//
// Every HDF5 handle is an RAII Hid, closed on every path; every failed call becomes a
// ProfilesError whose message carries the most specific reason on HDF5's error stack.
// The helpers below are the only HDF5 calls the profile file's schema, columnar writer,
// summary and reader make, so the same content always meets HDF5 through the same calls.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "storage/profiles_h5.hpp"

namespace chute::storage::h5 {

// "HDF5: <what> failed: <reason>", clearing HDF5's error stack.
std::string failure(const std::string& what);

// Runs f; a ProfilesError from it is rethrown with the file's path in front, so every
// message names the file it is about.
template <class F>
auto naming(const std::filesystem::path& path, F&& f) -> decltype(f()) {
  try {
    return f();
  } catch (const ProfilesError& e) {
    const std::string what = e.what();
    if (what.find(path.string()) != std::string::npos) throw;
    throw ProfilesError(path.string() + ": " + what);
  }
}

// Thin RAII over hid_t: every HDF5 handle is closed on every path, including exceptions.
using Closer = herr_t (*)(hid_t);

class Hid {
 public:
  Hid() = default;
  Hid(hid_t id, Closer close, const std::string& what) : id_(id), close_(close) {
    if (id_ < 0) throw ProfilesError(failure(what));
  }
  Hid(Hid&& o) noexcept : id_(std::exchange(o.id_, -1)), close_(o.close_) {}
  Hid& operator=(Hid&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, -1);
      close_ = o.close_;
    }
    return *this;
  }
  Hid(const Hid&) = delete;
  Hid& operator=(const Hid&) = delete;
  ~Hid() { reset(); }
  void reset() {
    if (id_ >= 0 && close_ != nullptr) close_(id_);
    id_ = -1;
  }
  // Closes now and throws ProfilesError if the close fails. A dataset's close writes its
  // cached chunks and a file's its metadata: where the disk fills, that is where the write
  // fails, and a discarded result would publish a file HDF5 cannot read (issue 28).
  void close_checked(const std::string& what);
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

void check(herr_t status, const std::string& what);

Hid make_group(hid_t parent, const char* name);
Hid open_group(hid_t parent, const char* name);
bool exists(hid_t loc, const char* path);

// Attributes: doubles, unsigned integers and variable-length UTF-8 strings.
void set_attr(hid_t obj, const char* name, double v);
void set_attr_u64(hid_t obj, const char* name, std::uint64_t v);
void set_attr(hid_t obj, const char* name, const std::string& v);
void set_attr(hid_t obj, const char* name, const char* v);
bool has_attr(hid_t obj, const char* name);
double get_attr_double(hid_t obj, const char* name);
std::uint64_t get_attr_u64(hid_t obj, const char* name);
std::string get_attr_string(hid_t obj, const char* name);

// Extendible datasets: (rows) or (rows, cols), unlimited in rows, chunked, compressed,
// with "units" and "description" attributes.
Hid create_dataset(hid_t loc, const char* name, hid_t type, hsize_t cols, const char* units,
                   const char* description);
Hid open_dataset(hid_t loc, const std::string& name);
// Current (rows, cols); cols == 0 for a 1-D dataset.
std::pair<hsize_t, hsize_t> shape(hid_t ds);
// Appends `rows` rows of `cols` values (cols == 0: 1-D) from `data`.
void append_rows(hid_t ds, hid_t memtype, const void* data, hsize_t rows);
// Rows [r0, r1) of a dataset into `out` (sized by the caller).
void read_rows(hid_t ds, hid_t memtype, hsize_t r0, hsize_t r1, void* out);

template <class T>
std::vector<T> read_all(hid_t ds, hid_t memtype) {
  const auto [rows, cols] = shape(ds);
  std::vector<T> out(static_cast<std::size_t>(rows * std::max<hsize_t>(cols, 1)));
  if (!out.empty()) {
    check(H5Dread(ds, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "H5Dread");
  }
  return out;
}

std::vector<double> read_doubles(hid_t loc, const std::string& name);
std::vector<std::uint64_t> read_u64(hid_t loc, const std::string& name);
// A complete 1-D array as a new dataset (same extendible layout as the series).
void write_array(hid_t loc, const char* name, const std::vector<double>& v, const char* units,
                 const char* description);
void write_array_u64(hid_t loc, const char* name, const std::vector<std::uint64_t>& v,
                     const char* units, const char* description);

// Dimension scales (HDF5's, as netCDF-4 uses them): a coordinate dataset marked as the
// scale of a dimension, attached to each axis it labels, so h5netcdf and xarray give every
// dataset named dimensions with coordinates. A group's datasets reference scales in that
// group or, for subgroups, in a parent group: netCDF-4 scoping, which h5netcdf follows.
void make_scale(hid_t ds, const char* name);
void attach(hid_t ds, hid_t scale, unsigned axis);
// A fixed-size coordinate (bin centres) as a new dataset, made the scale `name`.
Hid write_coordinate(hid_t loc, const char* name, const std::vector<double>& v, const char* units,
                     const char* description);
// Makes the existing 1-D dataset `name` of `loc` the scale of its own dimension.
Hid scale_of_itself(hid_t loc, const char* name);

// Files: opening one that must exist, and the durable replacement of a rewritten file.
Hid open_file(const std::filesystem::path& path, unsigned flags);
// Beside the file, with the storage layer's temporary prefix so a store's cleanup knows it.
// Removes a temporary file on scope exit unless published() was called: a write that fails
// (a full disk) leaves nothing half-written behind to fill the disk further.
class RemoveUnlessPublished {
 public:
  explicit RemoveUnlessPublished(std::filesystem::path path) : path_(std::move(path)) {}
  ~RemoveUnlessPublished() {
    std::error_code ec;
    if (!published_) std::filesystem::remove(path_, ec);
  }
  RemoveUnlessPublished(const RemoveUnlessPublished&) = delete;
  RemoveUnlessPublished& operator=(const RemoveUnlessPublished&) = delete;
  void published() { published_ = true; }

 private:
  std::filesystem::path path_;
  bool published_ = false;
};

std::filesystem::path temporary_name(const std::filesystem::path& path);
// Makes the rewritten file durable before it replaces the old one, so a crash during a
// rewrite leaves one complete file or the other.
void publish(const std::filesystem::path& tmp, const std::filesystem::path& path);

}  // namespace chute::storage::h5
