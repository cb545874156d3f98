#include "provenance/run/lammps_start.hpp"

#include <algorithm>
#include <cstdio>

#include "provenance/manifest/manifest_adapters.hpp"
#include "provenance/run/start_check.hpp"
#include "storage/lammps_data.hpp"

namespace chute::provenance {

namespace {

storage::TypeMap type_map_of(const Manifest& m) {
  return storage::type_map(m.initial.fine_types, m.initial.coarse_types, m.initial.frozen_types);
}

double highest_top(const core::State& s) {
  double top = 0.0;
  for (std::size_t k = 0; k < s.particles.size(); ++k)
    top = std::max(top, s.particles.position[k].z() + s.particles.radius[k]);
  return top;
}

}  // namespace

double profile_height_limit(const Manifest& m) {
  // The start must leave room for the dilation of the flow: 1.2 x its height.
  return profile_grid(m).z_max / 1.2;
}

PinnedStart pin_lammps_start(const Manifest& manifest, const std::filesystem::path& manifest_file) {
  const auto path = storage::resolve_lammps_data_path(manifest_file, manifest.initial.lammps_data);
  storage::LammpsStart start;
  try {
    start = storage::load_lammps_start(path, type_map_of(manifest),
                                       manifest.initial.lammps_data_sha256);
  } catch (const storage::StorageError& e) {
    // The data file's own message (file:line: ...), behind the manifest key that names it.
    throw storage::LammpsDataError(manifest_file.string() + ": initial.lammps_data: " + e.what());
  }
  check_start_state(start.state, manifest, manifest_file);
  PinnedStart pinned;
  pinned.manifest = manifest;
  pinned.manifest.initial.lammps_data_sha256 = start.sha256;
  pinned.bytes = std::move(start.text);
  pinned.top = highest_top(start.state);
  pinned.state = std::move(start.state);
  return pinned;
}

void require_profiles_cover(const PinnedStart& start, const std::filesystem::path& manifest_file) {
  if (start.top <= profile_height_limit(start.manifest)) return;
  char text[200];
  std::snprintf(
      text, sizeof text,
      "the pile in %s reaches z = %.4g, above what the profiles cover; set "
      "geometry.resting_height to at least %.4g",
      start.manifest.initial.lammps_data.c_str(), start.top,
      experiments::resting_height_for_grid(start.top * 1.2, start.manifest.particles.alpha));
  throw ManifestError(manifest_file.string() + ": geometry.resting_height: " + text);
}

core::State lammps_start_state(const storage::ObjectStore& objects, const Manifest& m) {
  const std::string& address = m.initial.lammps_data_sha256;
  const auto bytes = objects.get(address, "LAMMPS data start");
  const std::string text(bytes.view());
  return storage::parse_lammps_data(text, m.initial.lammps_data + " (stored as " + address + ")",
                                    type_map_of(m));
}

}  // namespace chute::provenance
