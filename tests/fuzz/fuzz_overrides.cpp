// `--set section.key=value` overrides (chute fork): one assignment per input line, applied
// to the tiny preset's manifest.
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_input.hpp"
#include "provenance/manifest/manifest.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const chute::provenance::Manifest base =
      chute::provenance::parse_manifest("preset = \"tiny\"\n", "tiny");
  std::vector<std::string> sets;
  std::istringstream in(chute::fuzz::text_of(data, size));
  for (std::string line; std::getline(in, line);) sets.push_back(line);
  try {
    chute::provenance::with_overrides(base, sets);
  } catch (const chute::provenance::ManifestError&) {
  }
  return 0;
}
