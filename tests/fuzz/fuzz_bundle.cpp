// The bundle reader: structure, CRCs and the trailing SHA-256 of a file from anywhere.
#include <cstdint>
#include <string>

#include "fuzz_input.hpp"
#include "storage/bundle_format.hpp"
#include "storage/errors.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  chute::fuzz::MemoryFile file(data, size);
  try {
    std::size_t total = 0;
    chute::storage::read_bundle(file.path(), [&](const std::string& name, std::string content) {
      total += name.size() + content.size();
    });
  } catch (const chute::storage::CorruptDataError&) {
  }
  return 0;
}
