#include "storage/zstd_stream.hpp"

#include <zstd.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "storage/errors.hpp"
#include "storage/posix_io.hpp"

namespace chute::storage {
namespace {

constexpr std::size_t kIoChunk = std::size_t{4} << 20;  // few syscalls, small resident buffer
// Decompression limit: content <= kMaxExpansion * compressed size + kExpansionSlack.
// Checkpoints (mostly full-entropy doubles) expand about 1.3 times, LAMMPS data text a few
// times; a frame of zeros can expand 30000 times.
constexpr std::uint64_t kMaxExpansion = 256;
constexpr std::uint64_t kExpansionSlack = std::uint64_t{64} << 20;

struct CCtxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct DCtxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

void check_compress(std::size_t code, const fs::path& file) {
  if (ZSTD_isError(code)) {
    throw StorageError("cannot compress " + file.string() + ": zstd " + ZSTD_getErrorName(code));
  }
}

}  // namespace

void zstd_compress_to_fd(std::string_view bytes, int fd, const fs::path& file,
                         const ZstdOptions& options) {
  std::unique_ptr<ZSTD_CCtx, CCtxDeleter> cctx(ZSTD_createCCtx());
  if (!cctx) throw StorageError("cannot compress " + file.string() + ": out of memory");
  check_compress(ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_compressionLevel, options.level), file);
  check_compress(ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_checksumFlag, 1), file);
  check_compress(ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_contentSizeFlag, 1), file);
  if (options.workers > 0) {
    // Fails only on a libzstd built without threads; compressing inline is then fine.
    ZSTD_CCtx_setParameter(cctx.get(), ZSTD_c_nbWorkers, options.workers);
  }
  check_compress(ZSTD_CCtx_setPledgedSrcSize(cctx.get(), bytes.size()), file);

  std::vector<char> out(kIoChunk);
  ZSTD_inBuffer in{bytes.data(), bytes.size(), 0};
  for (;;) {
    ZSTD_outBuffer o{out.data(), out.size(), 0};
    const std::size_t remaining = ZSTD_compressStream2(cctx.get(), &o, &in, ZSTD_e_end);
    check_compress(remaining, file);
    write_all(fd, out.data(), o.pos, file);
    if (remaining == 0) break;
  }
}

ByteBuffer zstd_decompress_fd(int fd, const fs::path& file, std::uint64_t file_size,
                              std::string_view label) {
  auto corrupt = [&](const std::string& problem) {
    return CorruptDataError(std::string(label) + ": " + problem);
  };
  std::unique_ptr<ZSTD_DCtx, DCtxDeleter> dctx(ZSTD_createDCtx());
  if (!dctx) throw StorageError(std::string(label) + ": out of memory for zstd");

  // A small object needs no 4 MiB read buffer (file_size only sizes it; reading goes on to
  // the end of the file whatever it says).
  std::vector<char> in_buffer(std::min<std::uint64_t>(kIoChunk, file_size + 1));
  ZSTD_inBuffer in{in_buffer.data(), read_up_to(fd, in_buffer.data(), in_buffer.size(), file), 0};
  if (in.size == 0) throw corrupt("empty file, expected a zstd frame");

  // Bounded, so a small damaged or hostile file (a "zstd bomb") cannot take unbounded memory:
  // the content may not exceed the size the frame declares (Chute always declares it) nor
  // kMaxExpansion times the compressed size (Chute's objects expand a few times at most).
  const unsigned long long declared = ZSTD_getFrameContentSize(in_buffer.data(), in.size);
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw corrupt("not a zstd frame (bad magic or header)");
  const std::uint64_t plausible = kMaxExpansion * file_size + kExpansionSlack;
  const bool known = declared != ZSTD_CONTENTSIZE_UNKNOWN;
  const std::uint64_t limit = known ? std::min<std::uint64_t>(declared, plausible) : plausible;
  if (known && declared > plausible)
    throw corrupt("the zstd frame declares " + std::to_string(declared) + " bytes from " +
                  std::to_string(file_size) + " compressed, more than the limit of " +
                  std::to_string(plausible) + " (" + std::to_string(kMaxExpansion) +
                  " times the file's size)");
  // The first buffer trusts the declaration only as far as Chute's own objects expand
  // (4x, plus 1 MiB); a frame that lies within the limit costs regrowth, not a large
  // zeroed allocation up front. One spare byte keeps the buffer from filling up when the
  // declaration is right, so it is never regrown then.
  const std::uint64_t first = std::min(4 * file_size + (std::uint64_t{1} << 20), limit);
  ByteBuffer content(std::min<std::uint64_t>(known ? declared : 4 * file_size, first) + 1);

  std::size_t produced = 0;
  bool frame_done = false;
  for (;;) {
    if (produced == content.size()) {
      if (produced > limit)
        throw corrupt("zstd content exceeds " + std::to_string(limit) + " bytes (" +
                      (known ? "the size its frame declares" : "the decompression limit") + ")");
      content.resize(
          static_cast<std::size_t>(std::min<std::uint64_t>(2 * content.size(), limit + 1)));
    }
    ZSTD_outBuffer out{content.data(), content.size(), produced};
    const std::size_t hint = ZSTD_decompressStream(dctx.get(), &out, &in);
    if (ZSTD_isError(hint)) throw corrupt(std::string("zstd ") + ZSTD_getErrorName(hint));
    produced = out.pos;
    if (hint == 0) {
      frame_done = true;
      break;
    }
    // Input used up while output space remains: zstd needs more of the file.
    if (in.pos == in.size && out.pos < out.size) {
      in = {in_buffer.data(), read_up_to(fd, in_buffer.data(), in_buffer.size(), file), 0};
      if (in.size == 0) break;
    }
  }
  if (!frame_done) throw corrupt("zstd frame truncated");
  if (produced > limit || (known && produced != declared))
    throw corrupt("zstd content is " + std::to_string(produced) + " bytes but its frame declares " +
                  std::to_string(declared));
  char extra;
  if (in.pos < in.size || read_up_to(fd, &extra, 1, file) > 0) {
    throw corrupt("unexpected bytes after the end of the zstd frame");
  }
  content.resize(produced);
  return content;
}

}  // namespace chute::storage
