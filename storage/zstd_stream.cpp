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

  std::vector<char> in_buffer(kIoChunk);
  ZSTD_inBuffer in{in_buffer.data(), read_up_to(fd, in_buffer.data(), in_buffer.size(), file), 0};
  if (in.size == 0) throw corrupt("empty file, expected a zstd frame");

  // The declared size is only an allocation hint, bounded by what the compressed size makes
  // plausible, so a damaged header cannot make us allocate absurd amounts. One spare byte
  // keeps the buffer from filling up when the hint is right, so it is never regrown then.
  const unsigned long long declared = ZSTD_getFrameContentSize(in_buffer.data(), in.size);
  if (declared == ZSTD_CONTENTSIZE_ERROR) throw corrupt("not a zstd frame (bad magic or header)");
  const std::uint64_t plausible = 64 * file_size + (std::uint64_t{1} << 20);
  const std::uint64_t guess = declared == ZSTD_CONTENTSIZE_UNKNOWN ? 4 * file_size : declared;
  ByteBuffer content(std::min(guess, plausible) + 1);

  std::size_t produced = 0;
  bool frame_done = false;
  for (;;) {
    if (produced == content.size()) content.resize(2 * content.size());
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
  char extra;
  if (in.pos < in.size || read_up_to(fd, &extra, 1, file) > 0) {
    throw corrupt("unexpected bytes after the end of the zstd frame");
  }
  content.resize(produced);
  return content;
}

}  // namespace chute::storage
