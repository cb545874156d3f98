// The TOML manifest reader: any bytes give a Manifest or a ManifestError, never a crash.
#include <cstdint>

#include "fuzz_input.hpp"
#include "provenance/manifest/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    chute::provenance::parse_manifest(chute::fuzz::text_of(data, size), "fuzz.toml");
  } catch (const chute::provenance::ManifestError&) {
  }
  return 0;
}
