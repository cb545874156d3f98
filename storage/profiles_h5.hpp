// One HDF5 file per run holding its profiles, time series and end-of-run summary.
//
// Layout (every dataset carries "units" and "description" attributes; README.md has the
// table of every dataset with its unit):
//   /                      attributes: format, format_version, run_id, manifest (the
//                          canonical text whose SHA-256 is run_id), code_version,
//                          parent_run and parent_step (forks only), alpha,
//                          coarse_mass_fraction, angle_deg, phi0, box_lx, box_ly, dt,
//                          profile_every, kinetic_energy_every, average_window,
//                          flow_start_step, z_min, z_max, bin_width, variance_bin_width,
//                          include_frozen, *_unit
//   /grid/z, z_edges       bin centres and edges of the profile grid (n, n + 1)
//   /grid/zv, zv_edges     the same for the coarser velocity-variance grid (nv, nv + 1)
//   /profiles/time         (t)     nominal flow time of each sample: dimension scale "time"
//   /profiles/z, z_variance (n), (nv)  bin centres again: dimension scales "z", "z_variance"
//   /profiles/step         (t)     engine step of each sample
//   /profiles/phi ...      (t, n)  phi, phi_fine, phi_coarse, phi_c, vx, vy, vz, shear_rate
//   /profiles/var_fine ... (t, nv) weight_fine, weight_coarse, var_fine, var_fine_{x,y,z},
//                                  var_coarse, var_coarse_{x,y,z}
//   /profiles/clipped_volume (t)
//   /series/step, time     hard links to /profiles/step, time
//   /series/flow_height, com_fine, com_coarse, segregation_index,
//           segregation_index_normalized  (t)
//   /kinetic_energy/time   (k) its own dimension scale "time"; step, translational,
//                          rotational, total (k)
//   /summary/...           only once written: z, z_variance (scales), the averaged profile
//                          (same names, 1-D), phi_c_window, the steady-state test
//                          (attributes steady, steady_*); bagnold/ (attributes + vx_fit);
//                          bursts/ (parallel datasets on the scale "burst", one row per
//                          burst); rdf/ (if given, on the scale "r")
// Every dataset has HDF5 dimension scales attached (netCDF-4 conventions), so
// xarray.open_dataset(path, group="profiles", engine="h5netcdf") gives phi etc. as
// (time, z) arrays with their coordinates and units. Strings are variable-length UTF-8.
// Sample datasets are chunked (one row per chunk for profiles) and extendible in time.
//
// Reproducibility: object timestamps are off, so the same calls give the same bytes.
// Appends are flushed one by one, so a killed run keeps every complete sample. Because
// an HDF5 file's layout depends on its history (reopening, freed space), finalize() and
// resume() rewrite the file from its content in one canonical pass: a run that was
// resumed from a checkpoint and an uninterrupted one end with byte-identical files.
//
// The code is split by concern: storage/h5_handles (RAII handles, the error stack, the
// HDF5 calls), profiles_schema (format number, field tables, columns, root attributes),
// profiles_columns (the columnar writer and the canonical rewrite), profiles_summary
// (/summary, one field table for write and read), profiles_reader and this writer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiments/observables.hpp"
#include "storage/errors.hpp"

namespace chute::storage {

// Any failure reading or writing a profile file (HDF5 error, wrong format, misuse).
class ProfilesError : public StorageError {
 public:
  using StorageError::StorageError;
};

// What identifies a run's profile file and how its samples are taken. All of it is stored
// as root attributes and read back exactly.
struct ProfilesMeta {
  std::string run_id;
  // The run's identity in full, so the file alone says what run it is: the canonical
  // manifest text (exactly the bytes whose SHA-256 is run_id), the code version that text
  // records, and for a fork its parent run and step (empty and 0 otherwise). Empty in
  // files of format_version 1, which did not store them.
  std::string manifest;
  std::string code_version;
  std::string parent_run;
  std::uint64_t parent_step = 0;
  double alpha = 2.0;
  double coarse_mass_fraction = 0.5;
  double angle_deg = 22.0;
  double phi0 = 0.581;
  double box_lx = 0.0;
  double box_ly = 0.0;
  double dt = 5.0e-5;
  double profile_every = 0.0;
  double kinetic_energy_every = 0.0;
  double average_window = 0.0;
  // Engine step of the start of flow (the tilt). Sample times are flow times, steps are
  // the engine's (settling included): time = (step - flow_start_step) * dt.
  std::uint64_t flow_start_step = 0;
  experiments::ProfileGrid grid;
};

struct ProfilesData {
  ProfilesMeta meta;
  std::vector<experiments::TimedProfile> profiles;
  std::vector<experiments::KineticEnergySample> kinetic_energy;
  std::optional<experiments::RunSummary> summary;
};

class ProfilesWriter {
 public:
  // A new file with no samples; an existing file at `path` is replaced.
  static ProfilesWriter create(const std::filesystem::path& path, const ProfilesMeta& meta);
  // An existing file, appending after its last samples (its meta is read back).
  static ProfilesWriter open(const std::filesystem::path& path);
  // For a run resumed from a checkpoint at `checkpoint_step`: drops the samples with a
  // later step (written after that checkpoint by the interrupted run) and any summary,
  // rewrites the file canonically and opens it for appending.
  static ProfilesWriter resume(const std::filesystem::path& path, std::uint64_t checkpoint_step);

  ProfilesWriter(ProfilesWriter&&) noexcept;
  ProfilesWriter& operator=(ProfilesWriter&&) noexcept;
  ~ProfilesWriter();  // closes without rewriting, like a killed run

  // Each appends one entry to every dataset of its group and flushes the file. The
  // profile must be on the file's grids (throws ProfilesError otherwise).
  void append_profile(const experiments::TimedProfile& sample);
  void append_kinetic_energy(const experiments::KineticEnergySample& sample);
  // Writes /summary once (throws if it exists); call before finalize().
  void write_summary(const experiments::RunSummary& summary);

  const ProfilesMeta& meta() const;
  std::size_t profile_count() const;
  std::size_t kinetic_energy_count() const;
  // The first stored raw segregation index: the normalization reference to restore
  // into experiments::SegregationNormalizer on resume. Empty if no profile is stored.
  std::optional<double> segregation_reference() const;

  // Closes and rewrites the file canonically, streaming (call at the end of a run).
  void finalize();
  // Closes without rewriting.
  void close();

 private:
  struct Impl;
  explicit ProfilesWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

struct ReadOptions {
  // Profile arrays are read only for samples with step >= this; earlier samples carry
  // their step, time, segregation values and clipped volume, with empty profile arrays
  // (grids set). For the end-of-run summary pass the averaging window's start, so a long
  // run's file is not read into memory whole.
  std::uint64_t profiles_from_step = 0;
};

// The file's content. Samples are read up to the last one complete in every dataset, so
// a file left by a run killed mid-append still reads.
ProfilesData read_profiles(const std::filesystem::path& path, const ReadOptions& options = {});

// What a file's /summary holds: nothing yet (a run in progress), everything, or all but
// the steady-state test (format_version 1 files). Throws ProfilesError for a file that is
// not a profile file.
enum class SummaryState { none, complete, without_steady };
SummaryState summary_state(const std::filesystem::path& path);

// Writes `data` as a new file in the canonical layout (the bytes depend on the content
// only; the same layout finalize() and resume() produce). Written to a temporary name and
// renamed, so `path` is never half-written. Every profile must carry full arrays.
void write_profiles(const std::filesystem::path& path, const ProfilesData& data);

// Keeps the samples with step <= keep_through_step, drops the summary, rewrites
// canonically, streaming (memory does not grow with the file). ProfilesWriter::resume is
// this followed by open.
void truncate_profiles(const std::filesystem::path& path, std::uint64_t keep_through_step);

}  // namespace chute::storage
