// The verified profile reader: a run's profiles.h5 reaches HDF5 only if it has the SHA-256
// its log recorded. The recorded hash here is that of the seed corpus's genuine file
// (corpus/fuzz_profiles/genuine.h5), so the seed is read in full and every mutation of it
// must be refused before libhdf5 (which is not hardened against hostile files) sees it.
#include <cstdint>

#include "core/sha256.hpp"
#include "fuzz_input.hpp"
#include "storage/errors.hpp"
#include "storage/profiles_h5.hpp"
#include "storage/profiles_integrity.hpp"

#ifndef CHUTE_FUZZ_GENUINE_PROFILES_SHA256
#error "the build passes the genuine seed file's SHA-256"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  chute::fuzz::MemoryFile file(data, size);
  try {
    chute::storage::verify_file_sha256(file.path(), CHUTE_FUZZ_GENUINE_PROFILES_SHA256,
                                       "the fuzz target");
    chute::storage::read_profiles(file.path());
  } catch (const chute::storage::StorageError&) {
  }
  return 0;
}
