// The canonical-manifest parser (a run's RunCreated text, a bundle's manifest entry).
#include <cstdint>
#include <stdexcept>

#include "fuzz_input.hpp"
#include "provenance/manifest/canonical.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    chute::provenance::parse_canonical(chute::fuzz::text_of(data, size), "fuzz canonical");
  } catch (const std::runtime_error&) {  // ManifestError and the parser's own errors
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
