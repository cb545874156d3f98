// The checkpoint decoder, both as raw Cap'n Proto bytes (first byte even) and as a stored
// object, zstd-compressed (first byte odd): decompression is bounded and decoding checks
// every list, so any bytes give a Checkpoint or a CorruptDataError.
#include <cstdint>

#include "fuzz_input.hpp"
#include "storage/checkpoint.hpp"
#include "storage/errors.hpp"
#include "storage/zstd_stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  try {
    if (data[0] % 2 == 0) {
      chute::storage::decode_checkpoint(chute::fuzz::text_of(data + 1, size - 1));
    } else {
      chute::fuzz::MemoryFile file(data + 1, size - 1);
      const auto bytes =
          chute::storage::zstd_decompress_fd(file.fd(), file.path(), size - 1, "fuzz object");
      chute::storage::decode_checkpoint(bytes.view());
    }
  } catch (const chute::storage::CorruptDataError&) {
  }
  return 0;
}
