// The columnar writer of a profile file (internal to storage/): an open file and its
// per-sample datasets, appended column-major in blocks of kRowBlock rows whether the rows
// come from memory (appends, write_profiles) or from another file (the canonical
// rewrite), so the same content always meets HDF5 through the same calls and gives the
// same bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "storage/h5_handles.hpp"
#include "storage/profiles_schema.hpp"

namespace chute::storage::h5 {

inline constexpr std::size_t kRowBlock = 64;

// Rows present in every column: a run killed mid-append may have extended some.
std::size_t complete_rows(hid_t file, const std::vector<Column>& columns);

// A block of one column's rows, in the buffer of the column's kind.
struct Buffers {
  std::vector<double> f64;
  std::vector<std::uint64_t> u64;
};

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

  void set_meta(const ProfilesMeta& m);
  void flush();
  // Creates the file and every sample dataset, empty, in a fixed order.
  void create_layout();
  // Opens an existing file for appending, dropping a partial last sample.
  void open_layout();
  void append_profiles(const std::vector<ex::TimedProfile>& samples);
  void append_energies(const std::vector<ex::KineticEnergySample>& samples);
  void close_all();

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

 private:
  void attach_scales(hid_t pg);
};

// The canonical rewrite: a fresh file holding the complete samples of `path` (those with
// step <= keep_through if given) and its summary if keep_summary, then renamed over it.
// Streams in blocks, so its memory use does not grow with the run.
void rewrite(const std::filesystem::path& path, std::optional<std::uint64_t> keep_through,
             bool keep_summary);

}  // namespace chute::storage::h5
