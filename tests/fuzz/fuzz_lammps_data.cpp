// The LAMMPS data reader, then the checks a data-file start must pass before a run is made
// of it (provenance/run/start_check.hpp).
#include <cstdint>
#include <stdexcept>

#include "fuzz_input.hpp"
#include "provenance/manifest/manifest.hpp"
#include "provenance/run/start_check.hpp"
#include "storage/errors.hpp"
#include "storage/lammps_data.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chute::provenance::Manifest m =
      chute::provenance::parse_manifest("preset = \"tiny\"\n", "tiny");
  static const auto types = chute::storage::type_map("1,3", "2,4", "3,4");
  try {
    const chute::core::State s =
        chute::storage::parse_lammps_data(chute::fuzz::text_of(data, size), "fuzz.data", types);
    chute::provenance::check_start_state(s, m, "fuzz.toml");
  } catch (const chute::storage::StorageError&) {
  } catch (const chute::provenance::ManifestError&) {
  }
  return 0;
}
