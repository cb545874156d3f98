// Reading a profile file back: its samples up to the last complete one, and its summary.
#include <algorithm>

#include "storage/h5_handles.hpp"
#include "storage/profiles_columns.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_schema.hpp"
#include "storage/profiles_summary.hpp"

namespace chute::storage {

using namespace h5;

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
    for (std::size_t f = 0; f < profile_fields().size(); ++f) {
      const hsize_t cols = pcols[1 + f].cols;
      Hid ds = open_dataset(file, pcols[1 + f].path);
      std::vector<double> row(cols);
      for (std::size_t t = first; t < rows; ++t) {
        read_rows(ds, H5T_NATIVE_DOUBLE, t, t + 1, row.data());
        profile_fields()[f].ref(d.profiles[t].profile) = row;
      }
    }
    for (std::size_t f = 0; f < sample_scalars().size(); ++f) {
      std::vector<double> v(rows);
      read_rows(open_dataset(file, sample_scalars()[f].path), H5T_NATIVE_DOUBLE, 0, rows, v.data());
      for (std::size_t t = 0; t < rows; ++t) sample_scalars()[f].ref(d.profiles[t]) = v[t];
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

SummaryState summary_state(const std::filesystem::path& path) {
  return naming(path, [&] {
    Hid file = open_file(path, H5F_ACC_RDONLY);
    read_meta(file);  // refuses what is not a profile file
    if (!exists(file, "summary")) return SummaryState::none;
    return summary_has_steady(file) ? SummaryState::complete : SummaryState::without_steady;
  });
}

}  // namespace chute::storage
