// Streaming zstd between memory and a file descriptor, one frame per file.
//
// Frames carry their content size (so a reader allocates once) and zstd's own checksum
// of the content (so corruption is caught even before the caller verifies a hash).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "storage/byte_buffer.hpp"

namespace chute::storage {

namespace fs = std::filesystem;

struct ZstdOptions {
  // Checkpoints are mostly full-entropy double mantissas: level 1 stores them as small as
  // level 3 does (about 202 B/particle either way) and writes ~15 % faster.
  int level = 1;
  int workers = 0;  // background compression threads; 0 compresses on the calling thread
};

// Compresses bytes as one frame and writes it to fd. file names the destination in errors.
void zstd_compress_to_fd(std::string_view bytes, int fd, const fs::path& file,
                         const ZstdOptions& options);

// Reads fd from its current offset to end of file, which must hold exactly one frame, and
// returns the decompressed content. Errors are CorruptDataError("<label>: <problem>"), e.g.
// "object objects/ab/cd..: zstd frame truncated". file_size only sizes buffers.
ByteBuffer zstd_decompress_fd(int fd, const fs::path& file, std::uint64_t file_size,
                              std::string_view label);

}  // namespace chute::storage
