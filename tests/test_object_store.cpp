// Content-addressed object store: addresses, immutability, atomic publication.
#include <catch2/catch.hpp>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include "core/sha256.hpp"
#include "storage/atomic_file.hpp"
#include "storage/byte_buffer.hpp"
#include "storage/errors.hpp"
#include "storage/object_store.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
using namespace chute::storage;
using chute::test::ScratchDir;
using chute::test::snapshot_tree;

namespace {

// Incompressible bytes, so the compressed object is as large as the input.
std::string noise(std::size_t n, std::uint64_t seed) {
  chute::test::TestRng rng(seed);
  std::string s(n, '\0');
  for (auto& c : s) c = static_cast<char>(rng.next() & 0xFF);
  return s;
}

// Every regular file below the objects directory, as relative paths.
std::vector<std::string> files_under(const fs::path& dir) {
  std::vector<std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(fs::relative(e.path(), dir).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

TEST_CASE("byte buffers start zeroed and keep their bytes when resized",
          "[storage][object_store]") {
  ByteBuffer small(10);
  REQUIRE(small.view() == std::string(10, '\0'));
  ByteBuffer big(std::size_t{5} << 20);  // large enough for the huge-page path
  REQUIRE(reinterpret_cast<std::uintptr_t>(big.data()) % 8 == 0);
  REQUIRE(big.view().find_first_not_of('\0') == std::string_view::npos);
  big.data()[0] = 'a';
  big.data()[big.size() - 1] = 'z';
  big.resize(std::size_t{12} << 20);  // beyond the mapping: moves
  REQUIRE(big.data()[0] == 'a');
  REQUIRE(big.data()[(std::size_t{5} << 20) - 1] == 'z');
  REQUIRE(big.data()[big.size() - 1] == '\0');
  big.resize(1);
  big.resize(100);  // regrowing within the mapping re-zeroes what the shrink dropped
  REQUIRE(big.view() == "a" + std::string(99, '\0'));
  ByteBuffer moved = std::move(big);
  REQUIRE(moved.size() == 100);
  REQUIRE(big.empty());
}

TEST_CASE("objects are stored compressed under the hash of their uncompressed bytes",
          "[storage][object_store]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const std::string bytes(100000, 'a');  // compresses to almost nothing
  const std::string address = store.put(bytes);
  REQUIRE(address == core::sha256_hex(bytes));

  const fs::path file = dir.path() / "objects" / address.substr(0, 2) / address.substr(2);
  REQUIRE(store.path_of(address) == file);
  REQUIRE(fs::is_regular_file(file));
  const std::string stored = chute::test::read_file(file);
  REQUIRE(stored.size() < 1000);
  REQUIRE(stored.substr(0, 4) == std::string("\x28\xb5\x2f\xfd", 4));  // zstd frame magic
  REQUIRE((fs::status(file).permissions() & fs::perms::all) ==
          (fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read));

  REQUIRE(store.get(address).view() == bytes);
  REQUIRE(store.contains(address));
  REQUIRE(store.list() == std::vector<std::string>{address});
}

TEST_CASE("putting an object that exists changes nothing", "[storage][object_store]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const std::string bytes = noise(5000, 1);
  const std::string address = store.put(bytes);
  struct stat before {};
  REQUIRE(::stat(store.path_of(address).c_str(), &before) == 0);
  const auto tree = snapshot_tree(dir.path());

  REQUIRE(store.put(bytes) == address);
  struct stat after {};
  REQUIRE(::stat(store.path_of(address).c_str(), &after) == 0);
  REQUIRE(after.st_ino == before.st_ino);  // not rewritten, not replaced
  REQUIRE(after.st_mtim.tv_nsec == before.st_mtim.tv_nsec);
  REQUIRE(after.st_mtim.tv_sec == before.st_mtim.tv_sec);
  REQUIRE(snapshot_tree(dir.path()) == tree);
}

TEST_CASE("reading leaves no trace and reports what is missing", "[storage][object_store]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const std::string absent = core::sha256_hex("never stored");
  REQUIRE_FALSE(store.contains(absent));
  REQUIRE_THROWS_AS(store.get(absent), NotFoundError);
  REQUIRE_THROWS_WITH(store.get(absent, "checkpoint"),
                      Catch::Contains("checkpoint " + absent + " not found in"));
  REQUIRE(store.list().empty());
  REQUIRE_FALSE(fs::exists(dir.path() / "objects"));  // nothing created by reading
  REQUIRE_THROWS_AS(store.get("not-an-address"), std::invalid_argument);
}

TEST_CASE("damaged objects are reported, never returned, never repaired",
          "[storage][object_store]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const std::string bytes = noise(20000, 2);
  const std::string address = store.put(bytes);
  const fs::path file = store.path_of(address);
  const std::string good = chute::test::read_file(file);

  struct Case {
    const char* name;
    std::string damaged;
    const char* problem;
  };
  std::string flipped = good;
  flipped[good.size() - 2] ^= 0x01;  // inside zstd's content checksum
  const std::vector<Case> cases = {
      {"truncated", good.substr(0, good.size() - 10), "zstd frame truncated"},
      {"empty", "", "empty file"},
      {"not zstd", std::string(50, 'q'), "not a zstd frame"},
      {"checksum", flipped, "zstd "},
      {"trailing", good + "xyz", "unexpected bytes after the end of the zstd frame"},
  };
  for (const auto& c : cases) {
    INFO(c.name);
    chute::test::overwrite_file(file, c.damaged);
    const auto before = snapshot_tree(dir.path());
    REQUIRE_THROWS_AS(store.get(address), CorruptDataError);
    REQUIRE_THROWS_WITH(store.get(address), Catch::StartsWith("object " + file.string() + ": ") &&
                                                Catch::Contains(c.problem));
    REQUIRE(snapshot_tree(dir.path()) == before);
    REQUIRE(store.contains(address));  // still there: a failed read deletes nothing
  }
}

TEST_CASE("temporary files never look like addresses", "[storage][object_store]") {
  ScratchDir dir;
  for (int i = 0; i < 20; ++i) {
    TempFile temp(dir.path());
    const std::string name = temp.path().filename().string();
    REQUIRE(is_temp_name(name));
    REQUIRE(name.front() == '.');  // not hex, so neither a fan-out nor an address name
  }
  REQUIRE(fs::is_empty(dir.path()));  // uncommitted temporaries remove themselves

  ObjectStore store(dir.path() / "objects");
  std::vector<std::string> expected;
  for (std::uint64_t i = 0; i < 30; ++i) {
    const std::string address = store.put(noise(100 + i, i));
    expected.push_back(address.substr(0, 2) + "/" + address.substr(2));
  }
  std::sort(expected.begin(), expected.end());
  REQUIRE(files_under(dir.path() / "objects") == expected);
}

TEST_CASE("a write that fails midway publishes nothing", "[storage][object_store]") {
  ScratchDir dir;
  ObjectStore store(dir.path() / "objects");
  const std::string bytes = noise(std::size_t{4} << 20, 3);
  const std::string address = core::sha256_hex(bytes);

  // Make the kernel refuse file growth past 1 MiB, so the compressed write fails with EFBIG
  // part way through (SIGXFSZ ignored so it is an error, not a kill).
  rlimit saved{};
  REQUIRE(::getrlimit(RLIMIT_FSIZE, &saved) == 0);
  auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 1 << 20;
  REQUIRE(::setrlimit(RLIMIT_FSIZE, &small) == 0);
  bool threw = false;
  std::string message;
  try {
    store.put(bytes);
  } catch (const StorageError& e) {
    threw = true;
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  ::signal(SIGXFSZ, old_handler);

  INFO(message);
  REQUIRE(threw);
  REQUIRE(message.find("cannot write") != std::string::npos);
  REQUIRE_FALSE(store.contains(address));
  REQUIRE(files_under(dir.path() / "objects").empty());  // the temporary was removed too

  REQUIRE(store.put(bytes) == address);  // and a retry succeeds
  REQUIRE(store.get(address).view() == bytes);
}
