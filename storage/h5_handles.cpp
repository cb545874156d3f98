#include "storage/h5_handles.hpp"

#include <fcntl.h>
#include <hdf5_hl.h>

#include <algorithm>

#include "storage/atomic_file.hpp"
#include "storage/posix_io.hpp"

namespace chute::storage::h5 {

namespace {

constexpr hsize_t kSeriesChunk = 1024;  // elements per chunk of a 1-D dataset

// HDF5's defaults do not suit a program that reports its own errors: it prints its error
// stack to stderr, and its exit handler closes files left open by a failed write, which
// HDF5 1.10 can crash on (a segfault after a write failed on a full disk). Chute closes
// every handle itself, so neither is needed. Runs before main, ahead of any HDF5 call.
const bool kHdf5Configured = [] {
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return true;
}();

// The most specific message on HDF5's error stack, shortened to the operating system's
// reason when there is one ("File too large", "No space left on device"); then clears it.
std::string hdf5_reason() {
  std::string desc;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
        if (n == 0 && e->desc != nullptr) *static_cast<std::string*>(out) = e->desc;
        return 0;
      },
      &desc);
  H5Eclear2(H5E_DEFAULT);
  const std::string key = "error message = '";
  if (const auto at = desc.find(key); at != std::string::npos) {
    const auto end = desc.find('\'', at + key.size());
    return desc.substr(at + key.size(), end == std::string::npos ? end : end - at - key.size());
  }
  return desc;
}

}  // namespace

std::string failure(const std::string& what) {
  const std::string reason = hdf5_reason();
  return "HDF5: " + what + " failed" + (reason.empty() ? "" : ": " + reason);
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw ProfilesError(failure(what));
}

namespace {

Hid group_plist() {
  Hid gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "H5Pcreate(group)");
  check(H5Pset_obj_track_times(gcpl, 0), "H5Pset_obj_track_times(group)");
  return gcpl;
}

}  // namespace

Hid make_group(hid_t parent, const char* name) {
  Hid gcpl = group_plist();
  return Hid(H5Gcreate2(parent, name, H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose,
             std::string("H5Gcreate ") + name);
}

Hid open_group(hid_t parent, const char* name) {
  return Hid(H5Gopen2(parent, name, H5P_DEFAULT), H5Gclose, std::string("H5Gopen ") + name);
}

bool exists(hid_t loc, const char* path) {
  return H5Lexists(loc, path, H5P_DEFAULT) > 0;
}

// ---------------------------------------------------------------------------------------
// Attributes.

namespace {

void set_attr(hid_t obj, const char* name, const void* value, hid_t type) {
  Hid space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate(scalar)");
  Hid attr(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
           std::string("H5Acreate ") + name);
  check(H5Awrite(attr, type, value), std::string("H5Awrite ") + name);
}

}  // namespace

void set_attr(hid_t obj, const char* name, double v) {
  set_attr(obj, name, &v, H5T_NATIVE_DOUBLE);
}

void set_attr_u64(hid_t obj, const char* name, std::uint64_t v) {
  set_attr(obj, name, &v, H5T_NATIVE_UINT64);
}

// Variable-length UTF-8, what h5py reads as str (fixed-length strings come back as bytes)
// and netCDF-4 writes. The manifest text goes in whole: it may hold newlines and quotes.
void set_attr(hid_t obj, const char* name, const std::string& v) {
  Hid type(H5Tcopy(H5T_C_S1), H5Tclose, "H5Tcopy");
  check(H5Tset_size(type, H5T_VARIABLE), "H5Tset_size");
  check(H5Tset_cset(type, H5T_CSET_UTF8), "H5Tset_cset");
  const char* text = v.c_str();
  set_attr(obj, name, &text, type);
}

void set_attr(hid_t obj, const char* name, const char* v) {
  set_attr(obj, name, std::string(v));
}

bool has_attr(hid_t obj, const char* name) {
  return H5Aexists(obj, name) > 0;
}

namespace {

Hid open_attr(hid_t obj, const char* name) {
  return Hid(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, std::string("H5Aopen ") + name);
}

}  // namespace

double get_attr_double(hid_t obj, const char* name) {
  double v = 0.0;
  check(H5Aread(open_attr(obj, name), H5T_NATIVE_DOUBLE, &v), std::string("H5Aread ") + name);
  return v;
}

std::uint64_t get_attr_u64(hid_t obj, const char* name) {
  std::uint64_t v = 0;
  check(H5Aread(open_attr(obj, name), H5T_NATIVE_UINT64, &v), std::string("H5Aread ") + name);
  return v;
}

std::string get_attr_string(hid_t obj, const char* name) {
  Hid attr = open_attr(obj, name);
  Hid type(H5Aget_type(attr), H5Tclose, "H5Aget_type");
  if (H5Tis_variable_str(type) > 0) {
    char* s = nullptr;
    // Read in the file's own string type: no character-set conversion to refuse.
    check(H5Aread(attr, type, &s), std::string("H5Aread ") + name);
    std::string out = s != nullptr ? s : "";
    H5free_memory(s);
    return out;
  }
  std::string buf(H5Tget_size(type), '\0');
  check(H5Aread(attr, type, buf.data()), std::string("H5Aread ") + name);
  buf.erase(std::find(buf.begin(), buf.end(), '\0'), buf.end());
  return buf;
}

// ---------------------------------------------------------------------------------------
// Extendible datasets: (rows) or (rows, cols), unlimited in rows.

Hid create_dataset(hid_t loc, const char* name, hid_t type, hsize_t cols, const char* units,
                   const char* description) {
  const int rank = cols == 0 ? 1 : 2;
  const hsize_t dims[2] = {0, cols};
  const hsize_t maxdims[2] = {H5S_UNLIMITED, cols};
  const hsize_t chunk[2] = {cols == 0 ? kSeriesChunk : 1, cols};
  Hid space(H5Screate_simple(rank, dims, maxdims), H5Sclose, "H5Screate_simple");
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "H5Pcreate(dataset)");
  check(H5Pset_obj_track_times(dcpl, 0), "H5Pset_obj_track_times");
  check(H5Pset_chunk(dcpl, rank, chunk), "H5Pset_chunk");
  // Shuffle + deflate: profiles are mostly smooth or zero above the pile; zlib output is
  // a pure function of its input, so compression keeps the bytes reproducible.
  check(H5Pset_shuffle(dcpl), "H5Pset_shuffle");
  check(H5Pset_deflate(dcpl, 4), "H5Pset_deflate");
  Hid ds(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
         std::string("H5Dcreate ") + name);
  set_attr(ds, "units", units);
  set_attr(ds, "description", description);
  return ds;
}

Hid open_dataset(hid_t loc, const std::string& name) {
  return Hid(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "H5Dopen " + name);
}

// Current (rows, cols); cols == 0 for a 1-D dataset.
std::pair<hsize_t, hsize_t> shape(hid_t ds) {
  Hid space(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_dims(space, dims, nullptr);
  if (rank < 1 || rank > 2) throw ProfilesError("HDF5: unexpected dataset rank");
  return {dims[0], rank == 2 ? dims[1] : 0};
}

// Appends `rows` rows of `cols` values (cols == 0: 1-D) from `data`.
void append_rows(hid_t ds, hid_t memtype, const void* data, hsize_t rows) {
  if (rows == 0) return;
  const auto [old_rows, cols] = shape(ds);
  const int rank = cols == 0 ? 1 : 2;
  const hsize_t new_dims[2] = {old_rows + rows, cols};
  check(H5Dset_extent(ds, new_dims), "H5Dset_extent");
  Hid file_space(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  const hsize_t start[2] = {old_rows, 0};
  const hsize_t count[2] = {rows, cols};
  check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr),
        "H5Sselect_hyperslab");
  Hid mem_space(H5Screate_simple(rank, count, nullptr), H5Sclose, "H5Screate_simple");
  check(H5Dwrite(ds, memtype, mem_space, file_space, H5P_DEFAULT, data), "H5Dwrite");
}

std::vector<double> read_doubles(hid_t loc, const std::string& name) {
  return read_all<double>(open_dataset(loc, name), H5T_NATIVE_DOUBLE);
}

std::vector<std::uint64_t> read_u64(hid_t loc, const std::string& name) {
  return read_all<std::uint64_t>(open_dataset(loc, name), H5T_NATIVE_UINT64);
}

// Writes a complete 1-D array as a new dataset (same extendible layout as the series).
void write_array(hid_t loc, const char* name, const std::vector<double>& v, const char* units,
                 const char* description) {
  Hid ds = create_dataset(loc, name, H5T_IEEE_F64LE, 0, units, description);
  append_rows(ds, H5T_NATIVE_DOUBLE, v.data(), v.size());
}

void write_array_u64(hid_t loc, const char* name, const std::vector<std::uint64_t>& v,
                     const char* units, const char* description) {
  Hid ds = create_dataset(loc, name, H5T_STD_U64LE, 0, units, description);
  append_rows(ds, H5T_NATIVE_UINT64, v.data(), v.size());
}

// ---------------------------------------------------------------------------------------
// Dimension scales (HDF5's, as netCDF-4 uses them): a coordinate dataset marked as the
// scale of a dimension, attached to each axis it labels, so h5netcdf and xarray give every
// dataset named dimensions with coordinates. A group's datasets reference scales in that
// group or, for subgroups, in a parent group: netCDF-4 scoping, which h5netcdf follows.

void make_scale(hid_t ds, const char* name) {
  check(H5DSset_scale(ds, name), std::string("H5DSset_scale ") + name);
}

void attach(hid_t ds, hid_t scale, unsigned axis) {
  check(H5DSattach_scale(ds, scale, axis), "H5DSattach_scale");
}

// A fixed-size coordinate (bin centres) as a new dataset, made the scale `name`.
Hid write_coordinate(hid_t loc, const char* name, const std::vector<double>& v, const char* units,
                     const char* description) {
  const hsize_t dims[1] = {v.size()};
  Hid space(H5Screate_simple(1, dims, nullptr), H5Sclose, "H5Screate_simple");
  Hid dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "H5Pcreate(dataset)");
  check(H5Pset_obj_track_times(dcpl, 0), "H5Pset_obj_track_times");
  Hid ds(H5Dcreate2(loc, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
         std::string("H5Dcreate ") + name);
  if (!v.empty())
    check(H5Dwrite(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
          std::string("H5Dwrite ") + name);
  set_attr(ds, "units", units);
  set_attr(ds, "description", description);
  make_scale(ds, name);
  return ds;
}

// Makes the existing 1-D dataset `name` of `loc` the scale of its own dimension.
Hid scale_of_itself(hid_t loc, const char* name) {
  Hid ds = open_dataset(loc, name);
  make_scale(ds, name);
  return ds;
}

// Rows [r0, r1) of a dataset into `out` (sized by the caller).
void read_rows(hid_t ds, hid_t memtype, hsize_t r0, hsize_t r1, void* out) {
  if (r1 <= r0) return;
  const auto [rows, cols] = shape(ds);
  if (r1 > rows) throw ProfilesError("HDF5: read past the end of a dataset");
  const int rank = cols == 0 ? 1 : 2;
  Hid file_space(H5Dget_space(ds), H5Sclose, "H5Dget_space");
  const hsize_t start[2] = {r0, 0};
  const hsize_t count[2] = {r1 - r0, cols};
  check(H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start, nullptr, count, nullptr),
        "H5Sselect_hyperslab");
  Hid mem_space(H5Screate_simple(rank, count, nullptr), H5Sclose, "H5Screate_simple");
  check(H5Dread(ds, memtype, mem_space, file_space, H5P_DEFAULT, out), "H5Dread");
}

Hid open_file(const std::filesystem::path& path, unsigned flags) {
  if (!std::filesystem::exists(path)) throw ProfilesError("no such file: " + path.string());
  return Hid(H5Fopen(path.c_str(), flags, H5P_DEFAULT), H5Fclose, "H5Fopen " + path.string());
}

// Beside the file, with the storage layer's temporary prefix so a store's cleanup knows it.
void Hid::close_checked(const std::string& what) {
  if (id_ < 0 || close_ == nullptr) return;
  const hid_t id = std::exchange(id_, -1);
  check(close_(id), what);
}

std::filesystem::path temporary_name(const std::filesystem::path& path) {
  return path.parent_path() /
         (std::string(TempFile::kPrefix) + path.filename().string() + ".rewrite");
}

// Makes the rewritten file durable before it replaces the old one, so a crash during
// finalize() or resume() leaves one complete file or the other.
void publish(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  // The closes were checked; opening the file again is HDF5's own word that it is whole
  // (its superblock, end of file and root group), before it replaces anything.
  open_file(tmp, H5F_ACC_RDONLY).close_checked("H5Fclose " + tmp.string());
  {
    UniqueFd fd = open_or_throw(tmp, O_RDONLY);
    fsync_or_throw(fd.get(), tmp);
  }
  rename_durably(tmp, path);
}

}  // namespace chute::storage::h5
