// Decompression is bounded: a small damaged or hostile object (a "zstd bomb" of zeros, a
// frame that lies about its size) is refused as corrupt without taking the memory it asks
// for. Before, the buffer doubled without a cap and a 400 KB bundle ended in bad_alloc.
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <zstd.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "storage/errors.hpp"
#include "storage/object_store.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using Catch::Matchers::Contains;
using chute::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

struct CCtxFree {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};

// One zstd frame of `bytes` zeros; with `declare`, the frame states its size.
std::string zero_bomb(std::uint64_t bytes, bool declare) {
  std::unique_ptr<ZSTD_CCtx, CCtxFree> c(ZSTD_createCCtx());
  ZSTD_CCtx_setParameter(c.get(), ZSTD_c_compressionLevel, 19);
  ZSTD_CCtx_setParameter(c.get(), ZSTD_c_contentSizeFlag, declare ? 1 : 0);
  if (declare) ZSTD_CCtx_setPledgedSrcSize(c.get(), bytes);
  const std::vector<char> zeros(std::size_t{1} << 20, 0);
  std::string out;
  std::vector<char> buf(ZSTD_CStreamOutSize());
  for (std::uint64_t done = 0; done < bytes; done += zeros.size()) {
    const bool last = done + zeros.size() >= bytes;
    ZSTD_inBuffer in{zeros.data(), zeros.size(), 0};
    for (;;) {
      ZSTD_outBuffer o{buf.data(), buf.size(), 0};
      const std::size_t left =
          ZSTD_compressStream2(c.get(), &o, &in, last ? ZSTD_e_end : ZSTD_e_continue);
      REQUIRE_FALSE(ZSTD_isError(left));
      out.append(buf.data(), o.pos);
      if (last ? left == 0 : in.pos == in.size) break;
    }
  }
  return out;
}

long peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024;
}

// Plants `frame` as the object at some address (as a damaged store or bundle would).
std::string plant(const storage::ObjectStore& objects, const std::string& frame) {
  const std::string address(64, 'a');
  fs::create_directories(objects.path_of(address).parent_path());
  std::ofstream(objects.path_of(address), std::ios::binary) << frame;
  return address;
}

}  // namespace

TEST_CASE("a zstd bomb declaring its size is refused before decompressing",
          "[storage][zstd][hardening]") {
  ScratchDir dir;
  const storage::ObjectStore objects(dir.path() / "objects");
  const std::string frame = zero_bomb(std::uint64_t{1} << 30, true);
  REQUIRE(frame.size() < 100'000);
  const std::string address = plant(objects, frame);
  const long before = peak_rss_mib();
  CHECK_THROWS_AS(objects.get(address), storage::CorruptDataError);
  CHECK_THROWS_WITH(objects.get(address), Contains("more than the limit"));
  CHECK(peak_rss_mib() - before < 200);
}

TEST_CASE("a zstd bomb of unknown size stops at the decompression limit",
          "[storage][zstd][hardening]") {
  ScratchDir dir;
  const storage::ObjectStore objects(dir.path() / "objects");
  const std::string frame = zero_bomb(std::uint64_t{1} << 30, false);
  const std::string address = plant(objects, frame);
  const long before = peak_rss_mib();
  CHECK_THROWS_WITH(objects.get(address), Contains("exceeds") && Contains("decompression limit"));
  // The limit is 256 x the compressed size plus 64 MiB: far below the 1 GiB asked for.
  CHECK(peak_rss_mib() - before < 400);
}

TEST_CASE("ordinary objects still decompress in full", "[storage][zstd][hardening]") {
  ScratchDir dir;
  storage::ObjectStore objects(dir.path() / "objects");
  // Compressible far beyond the ratio limit, but within the 64 MiB slack: still read.
  const std::string text(std::size_t{16} << 20, 'x');
  const std::string address = objects.put(text);
  CHECK(objects.get(address).view() == text);
}
