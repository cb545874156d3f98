#include "storage/profiles_h5.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <hdf5_hl.h>

#include <algorithm>
#include <array>
#include <cstring>
#include <limits>
#include <utility>

#include "storage/atomic_file.hpp"
#include "storage/posix_io.hpp"

namespace chute::storage {

namespace ex = chute::experiments;

namespace {

constexpr const char* kFormat = "chute-profiles";
// 2: the manifest, code version and parent as root attributes, nominal sample times,
// dimension scales, variable-length strings, the steady-state test. Version 1 files read.
constexpr std::uint64_t kFormatVersion = 2;
constexpr const char* kEnergyUnit = "rho g d^4";
constexpr hsize_t kSeriesChunk = 1024;  // elements per chunk of a 1-D dataset

// ---------------------------------------------------------------------------------------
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

std::string failure(const std::string& what) {
  const std::string reason = hdf5_reason();
  return "HDF5: " + what + " failed" + (reason.empty() ? "" : ": " + reason);
}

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

// ---------------------------------------------------------------------------------------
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
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

void check(herr_t status, const std::string& what) {
  if (status < 0) throw ProfilesError(failure(what));
}

Hid group_plist() {
  Hid gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose, "H5Pcreate(group)");
  check(H5Pset_obj_track_times(gcpl, 0), "H5Pset_obj_track_times(group)");
  return gcpl;
}

Hid make_group(hid_t parent, const char* name) {
  Hid gcpl = group_plist();
  return Hid(H5Gcreate2(parent, name, H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose,
             std::string("H5Gcreate ") + name);
}

bool exists(hid_t loc, const char* path) {
  return H5Lexists(loc, path, H5P_DEFAULT) > 0;
}

// ---------------------------------------------------------------------------------------
// Attributes: doubles, unsigned integers and fixed-length UTF-8 strings.

void set_attr(hid_t obj, const char* name, const void* value, hid_t type) {
  Hid space(H5Screate(H5S_SCALAR), H5Sclose, "H5Screate(scalar)");
  Hid attr(H5Acreate2(obj, name, type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
           std::string("H5Acreate ") + name);
  check(H5Awrite(attr, type, value), std::string("H5Awrite ") + name);
}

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

Hid open_attr(hid_t obj, const char* name) {
  return Hid(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose, std::string("H5Aopen ") + name);
}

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

template <class T>
std::vector<T> read_all(hid_t ds, hid_t memtype) {
  const auto [rows, cols] = shape(ds);
  std::vector<T> out(static_cast<std::size_t>(rows * std::max<hsize_t>(cols, 1)));
  if (!out.empty()) {
    check(H5Dread(ds, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "H5Dread");
  }
  return out;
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

// ---------------------------------------------------------------------------------------
// The fields of a profile sample, in the order they are created and written.

using VecRef = std::vector<double>& (*)(ex::Profile&);
struct ProfileField {
  const char* name;
  bool on_variance_grid;
  const char* units;
  const char* description;
  VecRef ref;
};

#define CHUTE_FIELD(member) [](ex::Profile& p) -> std::vector<double>& { return p.member; }
const ProfileField kProfileFields[] = {
    {"phi", false, "1", "solid area fraction (exact slab volume / bin volume)", CHUTE_FIELD(phi)},
    {"phi_fine", false, "1", "solid area fraction of fine particles", CHUTE_FIELD(phi_fine)},
    {"phi_coarse", false, "1", "solid area fraction of coarse particles", CHUTE_FIELD(phi_coarse)},
    {"phi_c", false, "1", "coarse share of the solid area, phi_coarse / phi", CHUTE_FIELD(phi_c)},
    {"vx", false, "sqrt(g d)", "area-weighted mean velocity, flow direction", CHUTE_FIELD(vx)},
    {"vy", false, "sqrt(g d)", "area-weighted mean velocity, span direction", CHUTE_FIELD(vy)},
    {"vz", false, "sqrt(g d)", "area-weighted mean velocity, gradient direction", CHUTE_FIELD(vz)},
    {"shear_rate", false, "sqrt(g/d)", "d vx / dz, central differences", CHUTE_FIELD(shear_rate)},
    {"weight_fine", true, "1", "solid area fraction of fines on the variance grid",
     CHUTE_FIELD(weight_fine)},
    {"weight_coarse", true, "1", "solid area fraction of coarse on the variance grid",
     CHUTE_FIELD(weight_coarse)},
    {"var_fine", true, "g d", "fine <|v - <v>_f|^2>, all three components summed",
     CHUTE_FIELD(var_fine)},
    {"var_fine_x", true, "g d", "fine velocity variance, x component",
     CHUTE_FIELD(var_fine_xyz[0])},
    {"var_fine_y", true, "g d", "fine velocity variance, y component",
     CHUTE_FIELD(var_fine_xyz[1])},
    {"var_fine_z", true, "g d", "fine velocity variance, z component",
     CHUTE_FIELD(var_fine_xyz[2])},
    {"var_coarse", true, "g d", "coarse <|v - <v>_c|^2>, all three components summed",
     CHUTE_FIELD(var_coarse)},
    {"var_coarse_x", true, "g d", "coarse velocity variance, x component",
     CHUTE_FIELD(var_coarse_xyz[0])},
    {"var_coarse_y", true, "g d", "coarse velocity variance, y component",
     CHUTE_FIELD(var_coarse_xyz[1])},
    {"var_coarse_z", true, "g d", "coarse velocity variance, z component",
     CHUTE_FIELD(var_coarse_xyz[2])},
};
#undef CHUTE_FIELD

using ScalarRef = double& (*)(ex::TimedProfile&);
struct ScalarField {
  const char* path;
  const char* units;
  const char* description;
  ScalarRef ref;
};

const ScalarField kSampleScalars[] = {
    {"profiles/time", "sqrt(d/g)",
     "nominal flow time of the sample, k * profile_every (the step is the nearest to it)",
     [](ex::TimedProfile& s) -> double& { return s.time; }},
    {"profiles/clipped_volume", "d^3", "solid volume outside the z grid",
     [](ex::TimedProfile& s) -> double& { return s.profile.clipped_volume; }},
    {"series/flow_height", "d", "H: upper edge of the highest bin with phi >= 0.35",
     [](ex::TimedProfile& s) -> double& { return s.segregation.flow_height; }},
    {"series/com_fine", "d", "mass-weighted mean z of the mobile fines",
     [](ex::TimedProfile& s) -> double& { return s.segregation.com_fine; }},
    {"series/com_coarse", "d", "mass-weighted mean z of the mobile coarse particles",
     [](ex::TimedProfile& s) -> double& { return s.segregation.com_coarse; }},
    {"series/segregation_index", "1", "2 (COM_c - COM_f) / H; +1 coarse on top",
     [](ex::TimedProfile& s) -> double& { return s.segregation.index; }},
    {"series/segregation_index_normalized", "1", "segregation index / its start-of-flow value",
     [](ex::TimedProfile& s) -> double& { return s.segregation.index_normalized; }},
};

struct EnergyField {
  const char* name;
  const char* description;
  double (*get)(const ex::KineticEnergySample&);
};
const EnergyField kEnergyFields[] = {
    {"time", "nominal flow time of the sample, k * kinetic_energy_every",
     [](const ex::KineticEnergySample& e) { return e.time; }},
    {"translational", "sum of m |v|^2 / 2 over mobile particles",
     [](const ex::KineticEnergySample& e) { return e.translational; }},
    {"rotational", "sum of I |w|^2 / 2 over mobile particles, I = 2 m r^2 / 5",
     [](const ex::KineticEnergySample& e) { return e.rotational; }},
    {"total", "translational + rotational",
     [](const ex::KineticEnergySample& e) { return e.total(); }},
};

// ---------------------------------------------------------------------------------------
// Root attributes.

void write_meta(hid_t file, const ProfilesMeta& m) {
  set_attr(file, "format", kFormat);
  set_attr_u64(file, "format_version", kFormatVersion);
  set_attr(file, "run_id", m.run_id);
  set_attr(file, "manifest", m.manifest);
  set_attr(file, "code_version", m.code_version);
  if (!m.parent_run.empty()) {
    set_attr(file, "parent_run", m.parent_run);
    set_attr_u64(file, "parent_step", m.parent_step);
  }
  set_attr(file, "alpha", m.alpha);
  set_attr(file, "coarse_mass_fraction", m.coarse_mass_fraction);
  set_attr(file, "angle_deg", m.angle_deg);
  set_attr(file, "phi0", m.phi0);
  set_attr(file, "box_lx", m.box_lx);
  set_attr(file, "box_ly", m.box_ly);
  set_attr(file, "dt", m.dt);
  set_attr(file, "profile_every", m.profile_every);
  set_attr(file, "kinetic_energy_every", m.kinetic_energy_every);
  set_attr(file, "average_window", m.average_window);
  set_attr_u64(file, "flow_start_step", m.flow_start_step);
  set_attr(file, "z_min", m.grid.z_min);
  set_attr(file, "z_max", m.grid.z_max);
  set_attr(file, "bin_width", m.grid.bin_width);
  set_attr(file, "variance_bin_width", m.grid.variance_bin_width);
  set_attr_u64(file, "include_frozen", m.grid.include_frozen ? 1 : 0);
  set_attr(file, "length_unit", "d (mean fine-particle diameter)");
  set_attr(file, "time_unit", "sqrt(d/g)");
  set_attr(file, "velocity_unit", "sqrt(g d)");
  set_attr(file, "mass_unit",
           "rho d^3 (density rho = 1; a fine sphere of diameter d has mass pi/6)");
  set_attr(file, "energy_unit", "rho g d^4 (the mass unit rho d^3 times g d)");
  set_attr(file, "angle_unit", "degree");
  set_attr(file, "binning",
           "each particle adds the exact volume of its slab within a bin, divided by bin "
           "width x box area (the cross-section pi (r^2 - (z - z_i)^2) integrated over the "
           "bin); velocities weighted by the same volumes");
  set_attr(file, "frozen_base",
           m.grid.include_frozen ? "included in profiles; excluded from COM and kinetic energy"
                                 : "excluded from profiles, COM, H and kinetic energy");
}

ProfilesMeta read_meta(hid_t file) {
  if (get_attr_string(file, "format") != kFormat) {
    throw ProfilesError("not a chute profiles file (format attribute)");
  }
  const std::uint64_t version = get_attr_u64(file, "format_version");
  if (version < 1 || version > kFormatVersion) {
    throw ProfilesError("unsupported chute profiles format_version");
  }
  ProfilesMeta m;
  m.run_id = get_attr_string(file, "run_id");
  if (version >= 2) {
    m.manifest = get_attr_string(file, "manifest");
    m.code_version = get_attr_string(file, "code_version");
    if (H5Aexists(file, "parent_run") > 0) {
      m.parent_run = get_attr_string(file, "parent_run");
      m.parent_step = get_attr_u64(file, "parent_step");
    }
  }
  m.alpha = get_attr_double(file, "alpha");
  m.coarse_mass_fraction = get_attr_double(file, "coarse_mass_fraction");
  m.angle_deg = get_attr_double(file, "angle_deg");
  m.phi0 = get_attr_double(file, "phi0");
  m.box_lx = get_attr_double(file, "box_lx");
  m.box_ly = get_attr_double(file, "box_ly");
  m.dt = get_attr_double(file, "dt");
  m.profile_every = get_attr_double(file, "profile_every");
  m.kinetic_energy_every = get_attr_double(file, "kinetic_energy_every");
  m.average_window = get_attr_double(file, "average_window");
  // Added after the first files were written; those started their flow at step 0 as far
  // as anyone recorded.
  if (H5Aexists(file, "flow_start_step") > 0)
    m.flow_start_step = get_attr_u64(file, "flow_start_step");
  m.grid.z_min = get_attr_double(file, "z_min");
  m.grid.z_max = get_attr_double(file, "z_max");
  m.grid.bin_width = get_attr_double(file, "bin_width");
  m.grid.variance_bin_width = get_attr_double(file, "variance_bin_width");
  m.grid.include_frozen = get_attr_u64(file, "include_frozen") != 0;
  return m;
}

// ---------------------------------------------------------------------------------------
// Summary group.

void write_profile_arrays(hid_t g, const ex::Profile& avg, hid_t z, hid_t zv) {
  ex::Profile p = avg;
  for (const auto& f : kProfileFields) {
    write_array(g, f.name, f.ref(p), f.units, f.description);
    attach(open_dataset(g, f.name), f.on_variance_grid ? zv : z, 0);
  }
  set_attr(g, "clipped_volume", p.clipped_volume);
}

// The steady-state test (experiments/observables_steady.hpp) as attributes of /summary.
struct TrendAttr {
  const char* name;
  double ex::LinearTrend::*member;
};
constexpr TrendAttr kTrendAttrs[] = {{"slope", &ex::LinearTrend::slope},
                                     {"mean", &ex::LinearTrend::mean},
                                     {"change", &ex::LinearTrend::change}};

void write_steady(hid_t g, const ex::SteadyState& st) {
  set_attr_u64(g, "steady", st.steady ? 1 : 0);
  set_attr(g, "steady_span", st.span);
  set_attr(g, "steady_kinetic_energy_tolerance", st.kinetic_energy_tolerance);
  set_attr(g, "steady_flow_height_tolerance", st.flow_height_tolerance);
  for (const auto& [series, trend] : {std::pair{"kinetic_energy", &st.kinetic_energy},
                                      std::pair{"flow_height", &st.flow_height}}) {
    for (const auto& a : kTrendAttrs)
      set_attr(g, ("steady_" + std::string(series) + "_" + a.name).c_str(), trend->*a.member);
    set_attr_u64(g, ("steady_" + std::string(series) + "_samples").c_str(), trend->samples);
  }
  set_attr(g, "steady_definition",
           "steady = 1 when a least-squares line through the total kinetic energy, and one "
           "through H, over the samples of the averaging window each change by at most their "
           "tolerance across it: |slope * steady_span / mean| <= tolerance "
           "(steady_*_change is slope * steady_span / mean; slopes per sqrt(d/g))");
}

ex::SteadyState read_steady(hid_t g) {
  ex::SteadyState st;
  if (H5Aexists(g, "steady") <= 0) return st;  // format_version 1: not computed
  st.steady = get_attr_u64(g, "steady") != 0;
  st.span = get_attr_double(g, "steady_span");
  st.kinetic_energy_tolerance = get_attr_double(g, "steady_kinetic_energy_tolerance");
  st.flow_height_tolerance = get_attr_double(g, "steady_flow_height_tolerance");
  for (const auto& [series, trend] : {std::pair{"kinetic_energy", &st.kinetic_energy},
                                      std::pair{"flow_height", &st.flow_height}}) {
    for (const auto& a : kTrendAttrs)
      trend->*a.member =
          get_attr_double(g, ("steady_" + std::string(series) + "_" + a.name).c_str());
    trend->samples = get_attr_u64(g, ("steady_" + std::string(series) + "_samples").c_str());
  }
  return st;
}

void write_summary_group(hid_t file, const ex::RunSummary& s) {
  Hid g = make_group(file, "summary");
  set_attr(g, "window_start_time", s.window_start_time);
  set_attr(g, "window_end_time", s.window_end_time);
  set_attr_u64(g, "samples", s.samples);
  set_attr(g, "flow_height", s.flow_height);
  set_attr(g, "rolling_width", s.rolling_width);
  set_attr(g, "description",
           "time average over samples with window_start_time < t <= window_end_time: phi "
           "plain mean; phi_c, v as ratios of sums weighted by phi; variances weighted by "
           "each species' weight");
  write_steady(g, s.steady);
  Hid z = write_coordinate(g, "z", s.average.grid.centres(), "d", "profile bin centres");
  Hid zv = write_coordinate(g, "z_variance", s.average.variance_grid.centres(), "d",
                            "variance bin centres");
  write_profile_arrays(g, s.average, z, zv);
  write_array(g, "phi_c_window", s.phi_c_window, "1",
              "rolling mean of phi_c over a window of width rolling_width = 2 d (1 + alpha)");
  attach(open_dataset(g, "phi_c_window"), z, 0);

  Hid b = make_group(g, "bagnold");
  const ex::BagnoldFit& f = s.bagnold;
  set_attr(b, "amplitude", f.amplitude);
  set_attr(b, "flow_height", f.flow_height);
  set_attr(b, "phi0", f.phi0);
  set_attr(b, "angle_deg", f.angle_deg);
  set_attr(b, "residual_rms", f.residual_rms);
  set_attr(b, "r_squared", f.r_squared);
  set_attr_u64(b, "points", f.points);
  set_attr(b, "model",
           "vx = A (2/3) sqrt(phi0 g H^3 sin theta) [1 - (1 - z/H)^(3/2)], A least squares");
  write_array(b, "vx_fit", f.fitted, "sqrt(g d)", "fitted Bagnold profile on /summary/z");
  attach(open_dataset(b, "vx_fit"), z, 0);

  Hid bu = make_group(g, "bursts");
  auto column = [&](auto get) {
    std::vector<double> v;
    for (const auto& x : s.bursts) v.push_back(get(x));
    return v;
  };
  auto steps = [&](auto get) {
    std::vector<std::uint64_t> v;
    for (const auto& x : s.bursts) v.push_back(get(x));
    return v;
  };
  std::vector<std::uint64_t> number(s.bursts.size());
  for (std::size_t k = 0; k < number.size(); ++k) number[k] = k;
  write_array_u64(bu, "burst", number, "1", "burst number, in time order");
  Hid burst = scale_of_itself(bu, "burst");
  write_array_u64(bu, "start_step", steps([](const ex::Burst& x) { return x.start_step; }), "1",
                  "first step above the release threshold");
  write_array_u64(bu, "peak_step", steps([](const ex::Burst& x) { return x.peak_step; }), "1",
                  "step of maximum kinetic energy");
  write_array_u64(bu, "end_step", steps([](const ex::Burst& x) { return x.end_step; }), "1",
                  "last step above the release threshold");
  write_array(bu, "start_time", column([](const ex::Burst& x) { return x.start_time; }),
              "sqrt(d/g)", "burst start");
  write_array(bu, "peak_time", column([](const ex::Burst& x) { return x.peak_time; }), "sqrt(d/g)",
              "burst peak");
  write_array(bu, "end_time", column([](const ex::Burst& x) { return x.end_time; }), "sqrt(d/g)",
              "burst end");
  write_array(bu, "peak_energy", column([](const ex::Burst& x) { return x.peak_energy; }),
              kEnergyUnit, "kinetic energy at the peak");
  write_array(bu, "baseline_energy", column([](const ex::Burst& x) { return x.baseline_energy; }),
              kEnergyUnit, "running-median baseline at the peak");
  write_array(bu, "flow_height_start",
              column([](const ex::Burst& x) { return x.flow_height_start; }), "d",
              "H interpolated at the start");
  write_array(bu, "flow_height_end", column([](const ex::Burst& x) { return x.flow_height_end; }),
              "d", "H interpolated at the end");
  write_array(bu, "flow_height_max", column([](const ex::Burst& x) { return x.flow_height_max; }),
              "d", "largest H during the burst");
  write_array(bu, "delta_flow_height",
              column([](const ex::Burst& x) { return x.delta_flow_height(); }), "d",
              "flow_height_end - flow_height_start");
  for (const char* name : {"start_step", "peak_step", "end_step", "start_time", "peak_time",
                           "end_time", "peak_energy", "baseline_energy", "flow_height_start",
                           "flow_height_end", "flow_height_max", "delta_flow_height"})
    attach(open_dataset(bu, name), burst, 0);

  if (s.rdf) {
    const ex::Rdf& r = *s.rdf;
    Hid rg = make_group(g, "rdf");
    set_attr(rg, "bin_width", r.bin_width);
    set_attr(rg, "alpha", r.alpha);
    set_attr(rg, "slab_thickness", r.slab_thickness);
    set_attr_u64(rg, "particles", r.particles);
    set_attr(rg, "normalization",
             "g = pair_count / ideal_count; ideal = uniform points in the same slab, periodic "
             "in x and y, open in z, of thickness slab_thickness");
    write_array(rg, "r", r.r, "d", "shell centre");
    write_array(rg, "r_normalized", r.r_normalized, "1", "r / ((1 + alpha) d)");
    write_array(rg, "g_cc", r.g, "1", "coarse-coarse radial distribution function");
    write_array(rg, "pair_count", r.pair_count, "1", "unordered pairs in the shell");
    write_array(rg, "ideal_count", r.ideal_count, "1", "expected pairs, uniform slab");
    Hid rs = scale_of_itself(rg, "r");
    for (const char* name : {"r_normalized", "g_cc", "pair_count", "ideal_count"})
      attach(open_dataset(rg, name), rs, 0);
  }
}

ex::Profile read_profile_arrays(hid_t g, const ProfilesMeta& m) {
  ex::Profile p = ex::Profile::empty(m.grid.grid(), m.grid.variance_grid());
  for (const auto& f : kProfileFields) f.ref(p) = read_doubles(g, f.name);
  p.clipped_volume = get_attr_double(g, "clipped_volume");
  return p;
}

ex::RunSummary read_summary_group(hid_t file, const ProfilesMeta& m) {
  Hid g(H5Gopen2(file, "summary", H5P_DEFAULT), H5Gclose, "H5Gopen summary");
  ex::RunSummary s;
  s.window_start_time = get_attr_double(g, "window_start_time");
  s.window_end_time = get_attr_double(g, "window_end_time");
  s.samples = get_attr_u64(g, "samples");
  s.flow_height = get_attr_double(g, "flow_height");
  s.rolling_width = get_attr_double(g, "rolling_width");
  s.average = read_profile_arrays(g, m);
  s.steady = read_steady(g);
  s.phi_c_window = read_doubles(g, "phi_c_window");

  Hid b(H5Gopen2(g, "bagnold", H5P_DEFAULT), H5Gclose, "H5Gopen bagnold");
  s.bagnold.amplitude = get_attr_double(b, "amplitude");
  s.bagnold.flow_height = get_attr_double(b, "flow_height");
  s.bagnold.phi0 = get_attr_double(b, "phi0");
  s.bagnold.angle_deg = get_attr_double(b, "angle_deg");
  s.bagnold.residual_rms = get_attr_double(b, "residual_rms");
  s.bagnold.r_squared = get_attr_double(b, "r_squared");
  s.bagnold.points = get_attr_u64(b, "points");
  s.bagnold.fitted = read_doubles(b, "vx_fit");

  Hid bu(H5Gopen2(g, "bursts", H5P_DEFAULT), H5Gclose, "H5Gopen bursts");
  const auto start_step = read_u64(bu, "start_step");
  const auto peak_step = read_u64(bu, "peak_step");
  const auto end_step = read_u64(bu, "end_step");
  const auto start_time = read_doubles(bu, "start_time");
  const auto peak_time = read_doubles(bu, "peak_time");
  const auto end_time = read_doubles(bu, "end_time");
  const auto peak_energy = read_doubles(bu, "peak_energy");
  const auto baseline = read_doubles(bu, "baseline_energy");
  const auto h_start = read_doubles(bu, "flow_height_start");
  const auto h_end = read_doubles(bu, "flow_height_end");
  const auto h_max = read_doubles(bu, "flow_height_max");
  for (std::size_t i = 0; i < start_step.size(); ++i) {
    ex::Burst x;
    x.start_step = start_step[i];
    x.peak_step = peak_step[i];
    x.end_step = end_step[i];
    x.start_time = start_time[i];
    x.peak_time = peak_time[i];
    x.end_time = end_time[i];
    x.peak_energy = peak_energy[i];
    x.baseline_energy = baseline[i];
    x.flow_height_start = h_start[i];
    x.flow_height_end = h_end[i];
    x.flow_height_max = h_max[i];
    s.bursts.push_back(x);
  }

  if (exists(g, "rdf")) {
    Hid rg(H5Gopen2(g, "rdf", H5P_DEFAULT), H5Gclose, "H5Gopen rdf");
    ex::Rdf r;
    r.bin_width = get_attr_double(rg, "bin_width");
    r.alpha = get_attr_double(rg, "alpha");
    r.slab_thickness = get_attr_double(rg, "slab_thickness");
    r.particles = get_attr_u64(rg, "particles");
    r.r = read_doubles(rg, "r");
    r.r_normalized = read_doubles(rg, "r_normalized");
    r.g = read_doubles(rg, "g_cc");
    r.pair_count = read_doubles(rg, "pair_count");
    r.ideal_count = read_doubles(rg, "ideal_count");
    s.rdf = std::move(r);
  }
  return s;
}

Hid open_file(const std::filesystem::path& path, unsigned flags) {
  if (!std::filesystem::exists(path)) throw ProfilesError("no such file: " + path.string());
  return Hid(H5Fopen(path.c_str(), flags, H5P_DEFAULT), H5Fclose, "H5Fopen " + path.string());
}

// Beside the file, with the storage layer's temporary prefix so a store's cleanup knows it.
std::filesystem::path temporary_name(const std::filesystem::path& path) {
  return path.parent_path() /
         (std::string(TempFile::kPrefix) + path.filename().string() + ".rewrite");
}

// Makes the rewritten file durable before it replaces the old one, so a crash during
// finalize() or resume() leaves one complete file or the other.
void publish(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  {
    UniqueFd fd = open_or_throw(tmp, O_RDONLY);
    fsync_or_throw(fd.get(), tmp);
  }
  std::filesystem::rename(tmp, path);
  fsync_directory(path.has_parent_path() ? path.parent_path() : std::filesystem::path("."));
}

// ---------------------------------------------------------------------------------------
// Columns: every per-sample dataset, in the one order in which they are created and
// written. Writing is column-major in blocks of kRowBlock rows, whether the rows come
// from memory (appends, write_profiles) or from another file (the canonical rewrite), so
// the same content always meets HDF5 through the same calls.

constexpr std::size_t kRowBlock = 64;

enum class Kind { u64, f64 };

struct Column {
  std::string path;
  Kind kind;
  hsize_t cols;  // 0: one value per sample
  std::string units;
  std::string description;
  std::string z;  // the grid the columns lie on, or empty
};

std::vector<Column> profile_columns(const ex::ZGrid& g, const ex::ZGrid& vg) {
  std::vector<Column> c;
  c.push_back({"profiles/step", Kind::u64, 0, "1", "engine step of the sample", ""});
  for (const auto& f : kProfileFields) {
    c.push_back({std::string("profiles/") + f.name, Kind::f64,
                 f.on_variance_grid ? vg.count : g.count, f.units, f.description,
                 f.on_variance_grid ? "/grid/zv" : "/grid/z"});
  }
  for (const auto& f : kSampleScalars)
    c.push_back({f.path, Kind::f64, 0, f.units, f.description, ""});
  return c;
}

std::vector<Column> energy_columns() {
  std::vector<Column> c;
  c.push_back({"kinetic_energy/step", Kind::u64, 0, "1", "engine step of the sample", ""});
  for (const auto& f : kEnergyFields) {
    const bool is_time = std::strcmp(f.name, "time") == 0;
    c.push_back({std::string("kinetic_energy/") + f.name, Kind::f64, 0,
                 is_time ? "sqrt(d/g)" : kEnergyUnit, f.description, ""});
  }
  return c;
}

hid_t mem_type(Kind k) {
  return k == Kind::u64 ? H5T_NATIVE_UINT64 : H5T_NATIVE_DOUBLE;
}
hid_t file_type(Kind k) {
  return k == Kind::u64 ? H5T_STD_U64LE : H5T_IEEE_F64LE;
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

// Rows present in every column: a run killed mid-append may have extended some.
std::size_t complete_rows(hid_t file, const std::vector<Column>& columns) {
  std::size_t rows = std::numeric_limits<std::size_t>::max();
  for (const auto& c : columns)
    rows = std::min<std::size_t>(rows, shape(open_dataset(file, c.path)).first);
  return rows;
}

// How many of the first `rows` entries of an increasing step column are <= step.
std::size_t rows_through(hid_t file, const std::string& path, std::size_t rows,
                         std::uint64_t step) {
  std::vector<std::uint64_t> steps(rows);
  read_rows(open_dataset(file, path), H5T_NATIVE_UINT64, 0, rows, steps.data());
  return static_cast<std::size_t>(std::upper_bound(steps.begin(), steps.end(), step) -
                                  steps.begin());
}

// Fills rows [r0, r1) of one column from memory, into the buffer of the column's kind.
struct Buffers {
  std::vector<double> f64;
  std::vector<std::uint64_t> u64;
};

void fill_profile(std::size_t c, const std::vector<ex::TimedProfile>& s, std::size_t r0,
                  std::size_t r1, Buffers& b) {
  constexpr std::size_t fields = std::size(kProfileFields);
  if (c == 0) {
    for (std::size_t r = r0; r < r1; ++r) b.u64.push_back(s[r].step);
  } else if (c <= fields) {
    for (std::size_t r = r0; r < r1; ++r) {
      const auto& v = kProfileFields[c - 1].ref(const_cast<ex::Profile&>(s[r].profile));
      b.f64.insert(b.f64.end(), v.begin(), v.end());
    }
  } else {
    for (std::size_t r = r0; r < r1; ++r) {
      b.f64.push_back(kSampleScalars[c - 1 - fields].ref(const_cast<ex::TimedProfile&>(s[r])));
    }
  }
}

void fill_energy(std::size_t c, const std::vector<ex::KineticEnergySample>& s, std::size_t r0,
                 std::size_t r1, Buffers& b) {
  for (std::size_t r = r0; r < r1; ++r) {
    if (c == 0) {
      b.u64.push_back(s[r].step);
    } else {
      b.f64.push_back(kEnergyFields[c - 1].get(s[r]));
    }
  }
}

// An open file and its sample datasets: shared by the incremental writer and the
// canonical rewrite, so both create the same layout with the same calls.
struct Layout {
  std::filesystem::path path;
  ProfilesMeta meta;
  ex::ZGrid grid, variance_grid;
  Hid file;
  std::vector<Column> pcols, ecols;
  std::vector<Hid> pds, eds;  // parallel to pcols, ecols
  std::size_t profiles = 0, energies = 0;

  void set_meta(const ProfilesMeta& m) {
    meta = m;
    grid = meta.grid.grid();
    variance_grid = meta.grid.variance_grid();
    pcols = profile_columns(grid, variance_grid);
    ecols = energy_columns();
  }

  void flush() { check(H5Fflush(file, H5F_SCOPE_LOCAL), "H5Fflush"); }

  // Creates the file and every sample dataset, empty, in a fixed order.
  void create_layout() {
    Hid fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose, "H5Pcreate(file)");
    // The root group's creation properties come from the file creation list.
    check(H5Pset_obj_track_times(fcpl, 0), "H5Pset_obj_track_times(root)");
    file = Hid(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT), H5Fclose,
               "H5Fcreate " + path.string());
    write_meta(file, meta);

    Hid g = make_group(file, "grid");
    write_array(g, "z", grid.centres(), "d", "profile bin centres");
    write_array(g, "z_edges", grid.edges(), "d", "profile bin edges");
    write_array(g, "zv", variance_grid.centres(), "d", "variance bin centres");
    write_array(g, "zv_edges", variance_grid.edges(), "d", "variance bin edges");
    for (const char* name : {"z", "z_edges", "zv", "zv_edges"}) scale_of_itself(g, name);

    Hid pg = make_group(file, "profiles");
    Hid sg = make_group(file, "series");
    Hid eg = make_group(file, "kinetic_energy");
    for (const auto& c : pcols) {
      pds.push_back(create_dataset(file, c.path.c_str(), file_type(c.kind), c.cols, c.units.c_str(),
                                   c.description.c_str()));
      if (!c.z.empty()) set_attr(pds.back(), "z", c.z);
    }
    // The series share the profiles' sample axis; hard links avoid a second copy.
    check(H5Lcreate_hard(file, "profiles/step", sg, "step", H5P_DEFAULT, H5P_DEFAULT),
          "H5Lcreate_hard step");
    check(H5Lcreate_hard(file, "profiles/time", sg, "time", H5P_DEFAULT, H5P_DEFAULT),
          "H5Lcreate_hard time");
    for (const auto& c : ecols) {
      eds.push_back(create_dataset(file, c.path.c_str(), file_type(c.kind), c.cols, c.units.c_str(),
                                   c.description.c_str()));
    }
    attach_scales(pg);
  }

  // The profiles' time and z axes, and the kinetic energy's own time axis, as dimension
  // scales attached to every sample dataset (the series through their hard links).
  void attach_scales(hid_t pg) {
    Hid z = write_coordinate(pg, "z", grid.centres(), "d", "profile bin centres");
    Hid zv =
        write_coordinate(pg, "z_variance", variance_grid.centres(), "d", "variance bin centres");
    const std::size_t time = column_index(pcols, "profiles/time");
    make_scale(pds[time], "time");
    for (std::size_t c = 0; c < pcols.size(); ++c) {
      if (c == time) continue;
      attach(pds[c], pds[time], 0);
      if (pcols[c].cols > 0) attach(pds[c], pcols[c].z == "/grid/zv" ? zv : z, 1);
    }
    const std::size_t etime = column_index(ecols, "kinetic_energy/time");
    make_scale(eds[etime], "time");
    for (std::size_t c = 0; c < ecols.size(); ++c)
      if (c != etime) attach(eds[c], eds[etime], 0);
  }

  static std::size_t column_index(const std::vector<Column>& cols, const std::string& path) {
    for (std::size_t c = 0; c < cols.size(); ++c)
      if (cols[c].path == path) return c;
    throw ProfilesError("no column " + path);
  }

  void open_layout() {
    file = open_file(path, H5F_ACC_RDWR);
    set_meta(read_meta(file));
    for (const auto& c : pcols) pds.push_back(open_dataset(file, c.path));
    for (const auto& c : ecols) eds.push_back(open_dataset(file, c.path));
    profiles = complete_rows(file, pcols);
    energies = complete_rows(file, ecols);
    // Drop a partial last sample of a killed run, so new rows line up in every column.
    for (std::size_t c = 0; c < pcols.size(); ++c) truncate_rows(pds[c], pcols[c], profiles);
    for (std::size_t c = 0; c < ecols.size(); ++c) truncate_rows(eds[c], ecols[c], energies);
  }

  static void truncate_rows(hid_t ds, const Column& c, std::size_t rows) {
    if (shape(ds).first == rows) return;
    const hsize_t dims[2] = {rows, c.cols};
    check(H5Dset_extent(ds, dims), "H5Dset_extent(shrink)");
  }

  // Appends `rows` rows to every column of a group, column-major in blocks; `fill(c, r0,
  // r1, buffers)` supplies column c's rows [r0, r1).
  template <class Fill>
  static void append(const std::vector<Column>& cols, std::vector<Hid>& ds, std::size_t rows,
                     Fill&& fill) {
    Buffers b;
    for (std::size_t c = 0; c < cols.size(); ++c) {
      for (std::size_t r0 = 0; r0 < rows; r0 += kRowBlock) {
        const std::size_t r1 = std::min(rows, r0 + kRowBlock);
        b.f64.clear();
        b.u64.clear();
        fill(c, r0, r1, b);
        const std::size_t width = std::max<std::size_t>(cols[c].cols, 1) * (r1 - r0);
        const bool u = cols[c].kind == Kind::u64;
        if ((u ? b.u64.size() : b.f64.size()) != width) {
          throw ProfilesError("append: " + cols[c].path + " got rows of the wrong size");
        }
        append_rows(ds[c], mem_type(cols[c].kind),
                    u ? static_cast<const void*>(b.u64.data()) : b.f64.data(), r1 - r0);
      }
    }
  }

  void append_profiles(const std::vector<ex::TimedProfile>& samples) {
    for (const auto& s : samples) {
      if (!(s.profile.grid == grid) || !(s.profile.variance_grid == variance_grid)) {
        throw ProfilesError("append_profile: profile grid differs from the file's grid");
      }
    }
    append(pcols, pds, samples.size(),
           [&](std::size_t c, std::size_t r0, std::size_t r1, Buffers& b) {
             fill_profile(c, samples, r0, r1, b);
           });
    profiles += samples.size();
  }

  void append_energies(const std::vector<ex::KineticEnergySample>& samples) {
    append(ecols, eds, samples.size(),
           [&](std::size_t c, std::size_t r0, std::size_t r1, Buffers& b) {
             fill_energy(c, samples, r0, r1, b);
           });
    energies += samples.size();
  }

  void close_all() {
    pds.clear();
    eds.clear();
    file.reset();
  }
};

// Copies the first `rows` rows of every column of `src` into `dst`, in the same blocks.
void copy_columns(hid_t src, const std::vector<Column>& cols, std::vector<Hid>& dst,
                  std::size_t rows) {
  std::vector<Hid> in;
  for (const auto& c : cols) in.push_back(open_dataset(src, c.path));
  Layout::append(cols, dst, rows, [&](std::size_t c, std::size_t r0, std::size_t r1, Buffers& b) {
    const std::size_t n = std::max<std::size_t>(cols[c].cols, 1) * (r1 - r0);
    if (cols[c].kind == Kind::u64) {
      b.u64.resize(n);
      read_rows(in[c], H5T_NATIVE_UINT64, r0, r1, b.u64.data());
    } else {
      b.f64.resize(n);
      read_rows(in[c], H5T_NATIVE_DOUBLE, r0, r1, b.f64.data());
    }
  });
}

// The canonical rewrite: a fresh file holding the complete samples of `path` (those with
// step <= keep_through if given) and its summary if keep_summary, then renamed over it.
// Streams in blocks, so its memory use does not grow with the run.
void rewrite(const std::filesystem::path& path, std::optional<std::uint64_t> keep_through,
             bool keep_summary) {
  const std::filesystem::path tmp = temporary_name(path);
  {
    Hid src = open_file(path, H5F_ACC_RDONLY);
    Layout dst;
    dst.path = tmp;
    dst.set_meta(read_meta(src));
    std::size_t np = complete_rows(src, dst.pcols);
    std::size_t ne = complete_rows(src, dst.ecols);
    if (keep_through) {
      np = rows_through(src, "profiles/step", np, *keep_through);
      ne = rows_through(src, "kinetic_energy/step", ne, *keep_through);
    }
    dst.create_layout();
    copy_columns(src, dst.pcols, dst.pds, np);
    copy_columns(src, dst.ecols, dst.eds, ne);
    if (keep_summary && exists(src, "summary")) {
      write_summary_group(dst.file, read_summary_group(src, dst.meta));
    }
    dst.close_all();
  }
  publish(tmp, path);
}

}  // namespace

// ---------------------------------------------------------------------------------------
// The writer.

struct ProfilesWriter::Impl : Layout {
  std::optional<double> reference;
};

ProfilesWriter::ProfilesWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ProfilesWriter::ProfilesWriter(ProfilesWriter&&) noexcept = default;
ProfilesWriter& ProfilesWriter::operator=(ProfilesWriter&&) noexcept = default;
ProfilesWriter::~ProfilesWriter() = default;

ProfilesWriter ProfilesWriter::create(const std::filesystem::path& path, const ProfilesMeta& meta) {
  return naming(path, [&] {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->set_meta(meta);
    impl->create_layout();
    impl->flush();
    return ProfilesWriter(std::move(impl));
  });
}

ProfilesWriter ProfilesWriter::open(const std::filesystem::path& path) {
  return naming(path, [&] {
    auto impl = std::make_unique<Impl>();
    impl->path = path;
    impl->open_layout();
    if (exists(impl->file, "summary")) {
      throw ProfilesError("open: " + path.string() +
                          " already has a summary; use resume() to drop it");
    }
    if (impl->profiles > 0) {
      double first = ex::kNaN;
      read_rows(open_dataset(impl->file, "series/segregation_index"), H5T_NATIVE_DOUBLE, 0, 1,
                &first);
      impl->reference = first;
    }
    return ProfilesWriter(std::move(impl));
  });
}

ProfilesWriter ProfilesWriter::resume(const std::filesystem::path& path,
                                      std::uint64_t checkpoint_step) {
  return naming(path, [&] {
    truncate_profiles(path, checkpoint_step);
    return open(path);
  });
}

void ProfilesWriter::append_profile(const ex::TimedProfile& sample) {
  return naming(impl_->path, [&] {
    impl_->append_profiles({sample});
    if (!impl_->reference) impl_->reference = sample.segregation.index;
    impl_->flush();
  });
}

void ProfilesWriter::append_kinetic_energy(const ex::KineticEnergySample& sample) {
  return naming(impl_->path, [&] {
    impl_->append_energies({sample});
    impl_->flush();
  });
}

void ProfilesWriter::write_summary(const ex::RunSummary& summary) {
  return naming(impl_->path, [&] {
    if (exists(impl_->file, "summary")) throw ProfilesError("write_summary: summary exists");
    write_summary_group(impl_->file, summary);
    impl_->flush();
  });
}

const ProfilesMeta& ProfilesWriter::meta() const {
  return impl_->meta;
}
std::size_t ProfilesWriter::profile_count() const {
  return impl_->profiles;
}
std::size_t ProfilesWriter::kinetic_energy_count() const {
  return impl_->energies;
}
std::optional<double> ProfilesWriter::segregation_reference() const {
  return impl_->reference;
}

void ProfilesWriter::finalize() {
  return naming(impl_->path, [&] {
    impl_->close_all();
    rewrite(impl_->path, std::nullopt, true);
  });
}

void ProfilesWriter::close() {
  return naming(impl_->path, [&] { impl_->close_all(); });
}

// ---------------------------------------------------------------------------------------

ProfilesData read_profiles(const std::filesystem::path& path, const ReadOptions& options) {
  return naming(path, [&] {
    Hid file = open_file(path, H5F_ACC_RDONLY);
    ProfilesData d;
    d.meta = read_meta(file);
    const ex::ZGrid grid = d.meta.grid.grid();
    const ex::ZGrid vgrid = d.meta.grid.variance_grid();
    const std::vector<Column> pcols = profile_columns(grid, vgrid);
    const std::vector<Column> ecols = energy_columns();

    const std::size_t rows = complete_rows(file, pcols);
    std::vector<std::uint64_t> steps(rows);
    read_rows(open_dataset(file, "profiles/step"), H5T_NATIVE_UINT64, 0, rows, steps.data());
    // Profile arrays only from the first row at or after profiles_from_step (steps increase).
    const auto first = static_cast<std::size_t>(
        std::lower_bound(steps.begin(), steps.end(), options.profiles_from_step) - steps.begin());
    d.profiles.resize(rows);
    for (std::size_t t = 0; t < rows; ++t) {
      d.profiles[t].step = steps[t];
      d.profiles[t].profile.grid = grid;
      d.profiles[t].profile.variance_grid = vgrid;
    }
    for (std::size_t f = 0; f < std::size(kProfileFields); ++f) {
      const hsize_t cols = pcols[1 + f].cols;
      Hid ds = open_dataset(file, pcols[1 + f].path);
      std::vector<double> row(cols);
      for (std::size_t t = first; t < rows; ++t) {
        read_rows(ds, H5T_NATIVE_DOUBLE, t, t + 1, row.data());
        kProfileFields[f].ref(d.profiles[t].profile) = row;
      }
    }
    for (std::size_t f = 0; f < std::size(kSampleScalars); ++f) {
      std::vector<double> v(rows);
      read_rows(open_dataset(file, kSampleScalars[f].path), H5T_NATIVE_DOUBLE, 0, rows, v.data());
      for (std::size_t t = 0; t < rows; ++t) kSampleScalars[f].ref(d.profiles[t]) = v[t];
    }

    const std::size_t erows = complete_rows(file, ecols);
    std::vector<std::uint64_t> esteps(erows);
    std::vector<double> etime(erows), etrans(erows), erot(erows);
    read_rows(open_dataset(file, "kinetic_energy/step"), H5T_NATIVE_UINT64, 0, erows,
              esteps.data());
    read_rows(open_dataset(file, "kinetic_energy/time"), H5T_NATIVE_DOUBLE, 0, erows, etime.data());
    read_rows(open_dataset(file, "kinetic_energy/translational"), H5T_NATIVE_DOUBLE, 0, erows,
              etrans.data());
    read_rows(open_dataset(file, "kinetic_energy/rotational"), H5T_NATIVE_DOUBLE, 0, erows,
              erot.data());
    for (std::size_t i = 0; i < erows; ++i) {
      d.kinetic_energy.push_back({esteps[i], etime[i], etrans[i], erot[i]});
    }

    if (exists(file, "summary")) d.summary = read_summary_group(file, d.meta);
    return d;
  });
}

void write_profiles(const std::filesystem::path& path, const ProfilesData& data) {
  return naming(path, [&] {
    const std::filesystem::path tmp = temporary_name(path);
    {
      Layout w;
      w.path = tmp;
      w.set_meta(data.meta);
      w.create_layout();
      w.append_profiles(data.profiles);
      w.append_energies(data.kinetic_energy);
      if (data.summary) write_summary_group(w.file, *data.summary);
      w.close_all();
    }
    publish(tmp, path);
  });
}

void truncate_profiles(const std::filesystem::path& path, std::uint64_t keep_through_step) {
  return naming(path, [&] { rewrite(path, keep_through_step, false); });
}

}  // namespace chute::storage
