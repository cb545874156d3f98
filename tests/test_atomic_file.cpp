// Temporary files: published whole by commit(), and swept once their writer is dead.
#include <catch2/catch.hpp>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "storage/atomic_file.hpp"
#include "support/storage_fixtures.hpp"

using namespace chute;
namespace fs = std::filesystem;

namespace {

void age(const fs::path& file, std::chrono::seconds by) {
  fs::last_write_time(file, fs::last_write_time(file) - by);
}

}  // namespace

TEST_CASE("a committed temporary appears whole under its final name", "[storage][atomic_file]") {
  test::ScratchDir dir;
  {
    storage::TempFile temp(dir.path());
    CHECK(storage::is_temp_name(temp.path().filename().string()));
    storage::write_all(temp.fd(), "bytes", 5, temp.path());
    temp.commit(dir.path() / "final", 0644);
  }
  CHECK(test::read_file(dir.path() / "final") == "bytes");
  CHECK(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()) == 1);
}

TEST_CASE("only temporaries that are old and unlocked are swept", "[storage][atomic_file]") {
  test::ScratchDir dir;
  // What a killed writer leaves: a temporary nobody holds, written a while ago.
  const fs::path dead = dir.path() / ".tmp-deadbeef";
  std::ofstream(dead) << "partial";
  age(dead, std::chrono::seconds(120));
  // A temporary of a writer that is alive (held), however old.
  storage::TempFile live(dir.path());
  age(live.path(), std::chrono::seconds(120));
  // A fresh unlocked one: maybe a writer between creating and locking it.
  const fs::path young = dir.path() / ".tmp-cafef00d";
  std::ofstream(young) << "new";
  // Not a temporary at all.
  const fs::path other = dir.path() / "abcdef";
  std::ofstream(other) << "object";
  age(other, std::chrono::seconds(120));

  CHECK(storage::remove_abandoned_temporaries(dir.path()) == 1);
  CHECK_FALSE(fs::exists(dead));
  CHECK(fs::exists(live.path()));
  CHECK(fs::exists(young));
  CHECK(fs::exists(other));
}
