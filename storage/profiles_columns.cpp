#include "storage/profiles_columns.hpp"

#include <algorithm>
#include <cstring>
#include <limits>

#include "storage/profiles_summary.hpp"

namespace chute::storage::h5 {

// Rows present in every column: a run killed mid-append may have extended some.
std::size_t complete_rows(hid_t file, const std::vector<Column>& columns) {
  std::size_t rows = std::numeric_limits<std::size_t>::max();
  for (const auto& c : columns)
    rows = std::min<std::size_t>(rows, shape(open_dataset(file, c.path)).first);
  return rows;
}

namespace {

// How many of the first `rows` entries of an increasing step column are <= step.
std::size_t rows_through(hid_t file, const std::string& path, std::size_t rows,
                         std::uint64_t step) {
  std::vector<std::uint64_t> steps(rows);
  read_rows(open_dataset(file, path), H5T_NATIVE_UINT64, 0, rows, steps.data());
  return static_cast<std::size_t>(std::upper_bound(steps.begin(), steps.end(), step) -
                                  steps.begin());
}

void fill_profile(std::size_t c, const std::vector<ex::TimedProfile>& s, std::size_t r0,
                  std::size_t r1, Buffers& b) {
  const std::size_t fields = profile_fields().size();
  if (c == 0) {
    for (std::size_t r = r0; r < r1; ++r) b.u64.push_back(s[r].step);
  } else if (c <= fields) {
    for (std::size_t r = r0; r < r1; ++r) {
      const auto& v = profile_fields()[c - 1].ref(const_cast<ex::Profile&>(s[r].profile));
      b.f64.insert(b.f64.end(), v.begin(), v.end());
    }
  } else {
    for (std::size_t r = r0; r < r1; ++r) {
      b.f64.push_back(sample_scalars()[c - 1 - fields].ref(const_cast<ex::TimedProfile&>(s[r])));
    }
  }
}

void fill_energy(std::size_t c, const std::vector<ex::KineticEnergySample>& s, std::size_t r0,
                 std::size_t r1, Buffers& b) {
  for (std::size_t r = r0; r < r1; ++r) {
    if (c == 0) {
      b.u64.push_back(s[r].step);
    } else {
      b.f64.push_back(energy_fields()[c - 1].get(s[r]));
    }
  }
}

std::size_t column_index(const std::vector<Column>& cols, const std::string& path) {
  for (std::size_t c = 0; c < cols.size(); ++c)
    if (cols[c].path == path) return c;
  throw ProfilesError("no column " + path);
}

void truncate_rows(hid_t ds, const Column& c, std::size_t rows) {
  if (shape(ds).first == rows) return;
  const hsize_t dims[2] = {rows, c.cols};
  check(H5Dset_extent(ds, dims), "H5Dset_extent(shrink)");
}

}  // namespace

void Layout::set_meta(const ProfilesMeta& m) {
  meta = m;
  grid = meta.grid.grid();
  variance_grid = meta.grid.variance_grid();
  pcols = profile_columns(grid, variance_grid);
  ecols = energy_columns();
}

void Layout::flush() {
  check(H5Fflush(file, H5F_SCOPE_LOCAL), "H5Fflush");
}

// Creates the file and every sample dataset, empty, in a fixed order.
void Layout::create_layout() {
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
void Layout::attach_scales(hid_t pg) {
  Hid z = write_coordinate(pg, "z", grid.centres(), "d", "profile bin centres");
  Hid zv = write_coordinate(pg, "z_variance", variance_grid.centres(), "d", "variance bin centres");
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

void Layout::open_layout() {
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

void Layout::append_profiles(const std::vector<ex::TimedProfile>& samples) {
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

void Layout::append_energies(const std::vector<ex::KineticEnergySample>& samples) {
  append(ecols, eds, samples.size(),
         [&](std::size_t c, std::size_t r0, std::size_t r1, Buffers& b) {
           fill_energy(c, samples, r0, r1, b);
         });
  energies += samples.size();
}

void Layout::close_all() {
  // Every close checked, the file's last: a failure is an exception, never a file that
  // looks written (each handle is released either way).
  for (auto* set : {&pds, &eds}) {
    for (auto& ds : *set) ds.close_checked("H5Dclose");
    set->clear();
  }
  if (file.get() >= 0) {
    check(H5Fflush(file, H5F_SCOPE_GLOBAL), "H5Fflush");
    file.close_checked("H5Fclose");
  }
}

namespace {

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

}  // namespace

void rewrite(const std::filesystem::path& path, std::optional<std::uint64_t> keep_through,
             bool keep_summary) {
  const std::filesystem::path tmp = temporary_name(path);
  RemoveUnlessPublished guard(tmp);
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
  guard.published();
}

}  // namespace chute::storage::h5
